"""Losses from rollout costs: scores should rank candidates like their costs J (lower J is better).

Costs are standardised per sample first: only the ranking within a decision matters,
not the scale of J, which varies with terrain. ``plain`` standardisation uses every
candidate's mean and std; when one candidate falls, its penalty inflates the std and
flattens every other difference towards zero. ``robust`` standardises by the candidates
that do not fall and ranks the falling ones a fixed ``FALL_Z`` behind the worst survivor.
The heads' losses (fall probability, cost advantage over the nominal in J units) are here
too: a standardised ranking cannot tell "all candidates alike" from "one is far better".
"""

from __future__ import annotations

import torch
import torch.nn.functional as F

LOSSES = ("listwise", "pairwise", "regression")
STANDARDISE = ("plain", "robust")
FALL_Z = 2.0  # robust: a falling candidate sits this many survivor-stds behind the worst survivor
MIN_STD = 1e-3  # robust: J units; survivors this alike are treated as ties, not amplified noise


def standardise(costs: torch.Tensor) -> torch.Tensor:
    return (costs - costs.mean(-1, keepdim=True)) / (costs.std(-1, keepdim=True) + 1e-6)


def robust_standardise(costs: torch.Tensor, fell: torch.Tensor) -> torch.Tensor:
    """Standardised by the non-falling candidates (all, where fewer than two survive)."""
    ok = ~fell.bool()
    ok = torch.where(ok.sum(-1, keepdim=True) >= 2, ok, torch.ones_like(ok))
    n = ok.sum(-1, keepdim=True).clamp_min(1)
    mean = torch.where(ok, costs, 0.0).sum(-1, keepdim=True) / n
    var = torch.where(ok, (costs - mean) ** 2, 0.0).sum(-1, keepdim=True) / (n - 1).clamp_min(1)
    z = (costs - mean) / var.sqrt().clamp_min(MIN_STD)
    worst = torch.where(ok, z, -torch.inf).max(-1, keepdim=True).values
    return torch.where(ok, z, worst + FALL_Z)


def standardised(costs: torch.Tensor, fell: torch.Tensor | None, kind: str) -> torch.Tensor:
    if kind == "robust" and fell is not None:
        return robust_standardise(costs, fell)
    if kind not in STANDARDISE:
        raise ValueError(f"model.loss.standardise={kind!r}: allowed: {', '.join(STANDARDISE)}")
    return standardise(costs)


def fall_loss(fall_logit: torch.Tensor, fell: torch.Tensor) -> torch.Tensor:
    """Binary cross-entropy of the per-candidate fall logits against the ``fell`` labels."""
    return F.binary_cross_entropy_with_logits(fall_logit, fell.float())


def gain_loss(advantage: torch.Tensor, costs: torch.Tensor, nominal: int, scale: float = 0.1) -> torch.Tensor:
    """Huber loss of the predicted advantage J_k - J_nominal (J units), in units of ``scale``."""
    target = costs - costs[:, nominal:nominal + 1]
    return F.smooth_l1_loss(advantage / scale, target / scale)


def listwise(scores: torch.Tensor, z: torch.Tensor, temperature: float = 0.5) -> torch.Tensor:
    """Cross-entropy between softmax(scores) and softmax(-z / temperature), z standardised J."""
    target = torch.softmax(-z / temperature, dim=-1)
    return -(target * torch.log_softmax(scores, dim=-1)).sum(-1).mean()


def pairwise(scores: torch.Tensor, z: torch.Tensor, margin: float = 0.1) -> torch.Tensor:
    """Logistic ranking loss over the pairs whose standardised costs z differ by > margin."""
    better = (z[:, :, None] + margin) < z[:, None, :]  # [B, i, j]: i clearly cheaper than j
    gaps = scores[:, None, :] - scores[:, :, None]  # s_j - s_i, should be negative
    return F.softplus(gaps)[better].mean() if better.any() else scores.sum() * 0.0


def regression(scores: torch.Tensor, z: torch.Tensor) -> torch.Tensor:
    """Scores regress onto the negated standardised costs."""
    return F.mse_loss(scores, -z)


def rollout_loss(kind: str, scores: torch.Tensor, costs: torch.Tensor, temperature: float = 0.5,
                 margin: float = 0.1, fell: torch.Tensor | None = None, standardise_kind: str = "plain"
                 ) -> torch.Tensor:
    z = standardised(costs, fell, standardise_kind)
    if kind == "listwise":
        return listwise(scores, z, temperature)
    if kind == "pairwise":
        return pairwise(scores, z, margin)
    if kind == "regression":
        return regression(scores, z)
    raise ValueError(f"model.loss.kind={kind!r}: allowed: {', '.join(LOSSES)}")
