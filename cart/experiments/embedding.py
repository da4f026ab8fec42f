"""Context-embedding analysis: t-SNE and how far masking moves a terrain's centroid."""

from __future__ import annotations

import numpy as np


def standardise(x: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Columns scaled by the reference set's std (units differ across a feature vector)."""
    return (x - ref.mean(axis=0)) / np.maximum(ref.std(axis=0), 1e-8)


def centroid_shift(normal: np.ndarray, blind: np.ndarray, labels: np.ndarray) -> float:
    """Mean |normal - blind centroid| per class over the mean distance between classes' normal centroids.

    Features are standardised by the normal samples first; NaN with fewer than two classes.
    """
    n, b = standardise(normal, normal), standardise(blind, normal)
    classes = np.unique(labels)
    if len(classes) < 2:
        return float("nan")
    cn = np.array([n[labels == c].mean(axis=0) for c in classes])
    cb = np.array([b[labels == c].mean(axis=0) for c in classes])
    shift = np.linalg.norm(cn - cb, axis=1).mean()
    between = np.mean([np.linalg.norm(cn[i] - cn[j]) for i in range(len(classes)) for j in range(i + 1, len(classes))])
    return float(shift / between) if between > 0 else float("nan")


def tsne(x: np.ndarray, perplexity: float, seed: int) -> np.ndarray:
    """2-D t-SNE of standardised features (scikit-learn), perplexity capped by the sample count."""
    from sklearn.manifold import TSNE

    z = standardise(x, x)
    perplexity = float(min(perplexity, max(1.0, (len(z) - 1) / 3)))
    return TSNE(n_components=2, perplexity=perplexity, init="pca", random_state=seed).fit_transform(z)
