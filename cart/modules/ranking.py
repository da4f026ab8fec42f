"""Per-sample selection metrics of a scorer against labelled costs (torch, batched)."""

from __future__ import annotations

import torch


def _ranks(x: torch.Tensor) -> torch.Tensor:
    return x.argsort(dim=-1).argsort(dim=-1).float()


def selection_metrics(scores: torch.Tensor, costs: torch.Tensor, nominal: int, fell: torch.Tensor | None = None,
                      chosen: torch.Tensor | None = None) -> dict[str, torch.Tensor]:
    """Per sample: top-1 agreement, regret J_sel - J_best, the regrets of always choosing the
    nominal candidate and of choosing uniformly at random (in expectation), Spearman rho of
    the scores; with ``fell``: whether the choice falls while some candidate does not (fall
    regret), whether the choice falls, whether the nominal does. ``chosen`` defaults to the
    highest score."""
    if chosen is None:
        chosen = scores.argmax(dim=-1)
    best = costs.min(dim=-1).values
    selected = costs.gather(-1, chosen[:, None]).squeeze(-1)
    rs, rc = _ranks(scores), _ranks(-costs)
    rs, rc = rs - rs.mean(-1, keepdim=True), rc - rc.mean(-1, keepdim=True)
    spearman = (rs * rc).sum(-1) / ((rs.norm(dim=-1) * rc.norm(dim=-1)) + 1e-9)
    return {
        "top1": (chosen == costs.argmin(dim=-1)).float(),
        "regret": selected - best,
        "nominal_regret": costs[:, nominal] - best,
        "random_regret": costs.mean(dim=-1) - best,
        "spearman": spearman,
        **_fall_metrics(chosen, fell, nominal),
    }


def _fall_metrics(chosen: torch.Tensor, fell: torch.Tensor | None, nominal: int) -> dict[str, torch.Tensor]:
    if fell is None:
        return {}
    fell = fell.bool()
    choice_falls = fell.gather(-1, chosen[:, None]).squeeze(-1)
    return {"fall_regret": (choice_falls & ~fell.all(dim=-1)).float(), "choice_falls": choice_falls.float(),
            "nominal_falls": fell[:, nominal].float()}
