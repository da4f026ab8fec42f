"""Losses from rollout costs: scores should rank candidates like their costs J (lower J is better).

Costs are standardised per sample first: only the ranking within a decision matters,
not the scale of J, which varies with terrain.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F

LOSSES = ("listwise", "pairwise", "regression")


def standardise(costs: torch.Tensor) -> torch.Tensor:
    return (costs - costs.mean(-1, keepdim=True)) / (costs.std(-1, keepdim=True) + 1e-6)


def listwise(scores: torch.Tensor, costs: torch.Tensor, temperature: float = 0.5) -> torch.Tensor:
    """Cross-entropy between softmax(scores) and softmax(-J / temperature)."""
    target = torch.softmax(-standardise(costs) / temperature, dim=-1)
    return -(target * torch.log_softmax(scores, dim=-1)).sum(-1).mean()


def pairwise(scores: torch.Tensor, costs: torch.Tensor, margin: float = 0.1) -> torch.Tensor:
    """Logistic ranking loss over the pairs whose standardised costs differ by > margin."""
    z = standardise(costs)
    better = (z[:, :, None] + margin) < z[:, None, :]  # [B, i, j]: i clearly cheaper than j
    gaps = scores[:, None, :] - scores[:, :, None]  # s_j - s_i, should be negative
    return F.softplus(gaps)[better].mean() if better.any() else scores.sum() * 0.0


def regression(scores: torch.Tensor, costs: torch.Tensor) -> torch.Tensor:
    """Scores regress onto the negated standardised costs."""
    return F.mse_loss(scores, -standardise(costs))


def rollout_loss(kind: str, scores: torch.Tensor, costs: torch.Tensor, temperature: float = 0.5,
                 margin: float = 0.1) -> torch.Tensor:
    if kind == "listwise":
        return listwise(scores, costs, temperature)
    if kind == "pairwise":
        return pairwise(scores, costs, margin)
    if kind == "regression":
        return regression(scores, costs)
    raise ValueError(f"model.loss.kind={kind!r}: allowed: {', '.join(LOSSES)}")
