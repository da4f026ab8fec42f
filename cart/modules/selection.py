"""Turning the model's per-candidate outputs into a decision (pure torch, batched).

A model with the fall and gain heads predicts, per candidate k, the probability p_k that
it falls and its cost advantage a_k = J_k - J_nominal in J's own units. The expected
cost difference to the nominal candidate is then

    d_k = a_k + fall_cost * (p_k - p_nominal)

and the decision leaves the nominal command only where the best d_k promises a gain
larger than ``margin`` (do no harm: a small predicted gain is within the model's error).
A model without those heads picks the highest ranking score.
"""

from __future__ import annotations

import torch


def expected_difference(advantage: torch.Tensor, fall_prob: torch.Tensor, nominal: int,
                        fall_cost: float) -> torch.Tensor:
    """d [B, K]: predicted expected cost of each candidate minus the nominal's."""
    return advantage + fall_cost * (fall_prob - fall_prob[:, nominal:nominal + 1])


def select(outputs: dict[str, torch.Tensor], nominal: int, margin: float = 0.0, fall_cost: float = 0.0
           ) -> torch.Tensor:
    """Chosen candidate per sample [B] from ``outputs`` (``score``; with heads also
    ``advantage`` and ``fall_logit``)."""
    if "advantage" not in outputs:
        return outputs["score"].argmax(dim=-1)
    d = expected_difference(outputs["advantage"], torch.sigmoid(outputs["fall_logit"]), nominal, fall_cost)
    d = d - d[:, nominal:nominal + 1]  # exactly 0 for the nominal itself
    best = d.argmin(dim=-1)
    gain = -d.gather(-1, best[:, None]).squeeze(-1)
    return torch.where(gain > margin, best, torch.full_like(best, nominal))
