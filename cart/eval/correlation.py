"""Correlation across variants (e.g. an offline metric against closed-loop success), with a
bootstrap CI that resamples the variants: with a dozen variants the interval is the finding."""

from __future__ import annotations

import numpy as np


def average_ranks(x: np.ndarray) -> np.ndarray:
    """Ranks 0..n-1, ties sharing their mean rank (as Spearman's rho needs)."""
    x = np.asarray(x, dtype=float)
    order = np.argsort(x, kind="stable")
    ranks = np.empty(x.size)
    ranks[order] = np.arange(x.size, dtype=float)
    for value in np.unique(x):
        tied = x == value
        ranks[tied] = ranks[tied].mean()
    return ranks


def pearson(x: np.ndarray, y: np.ndarray) -> float:
    """Pearson's r; nan where either side is constant (no correlation is defined)."""
    x, y = np.asarray(x, dtype=float) - np.mean(x), np.asarray(y, dtype=float) - np.mean(y)
    den = float(np.sqrt((x * x).sum() * (y * y).sum()))
    return float((x * y).sum() / den) if den > 1e-12 else float("nan")


def spearman(x: np.ndarray, y: np.ndarray) -> float:
    return pearson(average_ranks(x), average_ranks(y))


def correlation(x: np.ndarray, y: np.ndarray, rng: np.random.Generator, n_boot: int = 2000,
                q: float = 0.95) -> dict:
    """Spearman's rho and Pearson's r of paired values, each with a percentile CI over
    resampled pairs; pairs with a non-finite side are left out (``n`` says how many count)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    keep = np.isfinite(x) & np.isfinite(y)
    x, y = x[keep], y[keep]
    out: dict = {"n": int(x.size)}
    for name, fn in (("spearman", spearman), ("pearson", pearson)):
        value = fn(x, y) if x.size >= 3 else float("nan")
        lo = hi = float("nan")
        if np.isfinite(value):
            idx = rng.integers(0, x.size, size=(n_boot, x.size))
            boot = np.array([fn(x[i], y[i]) for i in idx])
            boot = boot[np.isfinite(boot)]
            if boot.size:
                lo, hi = float(np.quantile(boot, (1 - q) / 2)), float(np.quantile(boot, (1 + q) / 2))
        out[name], out[f"{name}_ci95"] = value, [lo, hi]
    return out
