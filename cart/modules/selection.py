"""Turning the model's per-candidate outputs into a decision (pure torch, batched).

A model with the fall and gain heads predicts, per candidate k, the probability p_k that
it falls and its cost advantage a_k = J_k - J_nominal in J's own units. The expected
cost difference to the nominal candidate is then

    d_k = a_k + fall_cost * (p_k - p_nominal)

and the decision leaves the nominal command only where the best d_k promises a gain
larger than ``margin`` (do no harm: a small predicted gain is within the model's error).
With ``keep`` the reference is another candidate per sample (holding the command applied
now): it is left only for a predicted gain over it above the margin (hysteresis).
With ``gate`` the reference is also kept wherever its own predicted fall probability is at
most ``gate``: the rule deviates only where it foresees a fall, not for small cost gains.
A model without those heads picks the highest ranking score.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields, replace

import torch

from cart.config.schema import DecisionRuleKeys


@dataclass
class SelectionRule(DecisionRuleKeys):
    """How CART turns predicted costs into the command it applies: the ``eval`` keys of
    :class:`~cart.config.schema.DecisionRuleKeys` (their meaning is documented there), as one value.
    None: the model's own, see :meth:`for_model`. Treated as immutable: derive with :meth:`over`."""

    @classmethod
    def from_mapping(cls, values: Mapping) -> SelectionRule:
        """The fields named in ``values`` (an ``eval`` config), as numbers; absent or null: unset."""
        def coerce(name: str, value):
            if value is None:
                return None
            return bool(value) if name == "hold" else int(value) if name == "speedup_after" else float(value)

        return cls(**{f.name: coerce(f.name, values.get(f.name)) for f in fields(cls)})

    @classmethod
    def of(cls, model) -> SelectionRule:
        """The rule ``model`` runs when nothing overrides it (no fall gate: a gate is never stored)."""
        return cls(margin=model.margin, hold=model.hold, fall_cost=model.fall_cost,
                   speedup_after=model.speedup_after, speedup_cost=model.speedup_cost,
                   max_alpha_step=model.max_alpha_step)

    def over(self, base: SelectionRule) -> SelectionRule:
        """This rule with ``base``'s value wherever this one leaves a key unset (None)."""
        return replace(base, **{f.name: value for f in fields(self) if (value := getattr(self, f.name)) is not None})

    def for_model(self, model) -> SelectionRule:
        """Every key this rule leaves unset taken from ``model``'s own rule."""
        return self.over(SelectionRule.of(model))

    def as_dict(self) -> dict:
        return asdict(self)

    @property
    def restricts(self) -> bool:
        """Whether candidates are re-priced against the command applied now before the rule runs."""
        return bool(self.speedup_cost) or self.max_alpha_step is not None

    @property
    def tracks_command(self) -> bool:
        """Whether the rule needs to know the command applied now."""
        return bool(self.hold) or (self.speedup_after or 1) > 1 or self.restricts


def expected_difference(advantage: torch.Tensor, fall_prob: torch.Tensor, nominal: int,
                        fall_cost: float) -> torch.Tensor:
    """d [B, K]: predicted expected cost of each candidate minus the nominal's."""
    return advantage + fall_cost * (fall_prob - fall_prob[:, nominal:nominal + 1])


def apply_rule(model, out: dict[str, torch.Tensor], margin: float | None, keep: torch.Tensor | None,
               gate: float | None, fall_cost: float | None) -> torch.Tensor:
    """:func:`select` with ``model``'s own margin and fall cost wherever they are not given (None)."""
    return select(out, model.nominal_index, model.margin if margin is None else margin,
                  model.fall_cost if fall_cost is None else fall_cost, keep, gate)


def select(outputs: dict[str, torch.Tensor], nominal: int, margin: float = 0.0, fall_cost: float = 0.0,
           keep: torch.Tensor | None = None, gate: float | None = None) -> torch.Tensor:
    """Chosen candidate per sample [B] from ``outputs`` (``score``; with heads also
    ``advantage`` and ``fall_logit``); ``keep`` [B]: the candidate the margin protects
    (default: the nominal); ``gate``: leave it only where its fall probability exceeds this."""
    if "advantage" not in outputs:
        return outputs["score"].argmax(dim=-1)
    fall_prob = torch.sigmoid(outputs["fall_logit"])
    d = expected_difference(outputs["advantage"], fall_prob, nominal, fall_cost)
    reference = torch.full_like(d[:, 0], nominal, dtype=torch.long) if keep is None else keep.long()
    d = d - d.gather(-1, reference[:, None])  # exactly 0 for the reference itself
    best = d.argmin(dim=-1)
    leave = -d.gather(-1, best[:, None]).squeeze(-1) > margin
    if gate is not None:
        leave &= fall_prob.gather(-1, reference[:, None]).squeeze(-1) > gate
    return torch.where(leave, best, reference)
