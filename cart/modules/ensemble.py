"""An ensemble of trained CART models that decides as one: each member scores the library from
its own context, and the decision rule (cart.modules.selection) reads the members' mean score,
mean predicted advantage and mean fall probability.

Why: with training seed 0 or 1 alone, the vision-only go2_powder model crosses 10 or 23 of the
same 30 validation courses (no hold, margin 0; docs/paradox_go2.md, "Training seeds move the
validation table"), and the fall heads, calibrated on their training samples, predict a tenth
of the falls on held-out probe courses.
Averaging models trained from different seeds is the standard cure for both (Lakshminarayanan
et al., "Simple and scalable predictive uncertainty estimation using deep ensembles", 2017).

The ensemble's context is its members' contexts side by side; members must share the world
they were trained for (robot, observation sizes, TSS library, heads).
"""

from __future__ import annotations

import torch
from torch import nn

from cart.modules.cart_module import CARTModule
from cart.modules.selection import apply_rule


class ModelEnsemble(nn.Module):
    def __init__(self, members: list[CARTModule]) -> None:
        super().__init__()
        if len(members) < 2:
            raise ValueError("an ensemble needs at least two members")
        first = members[0]
        for m in members[1:]:
            if not torch.equal(m.sequences, first.sequences) or m.nominal_index != first.nominal_index:
                raise ValueError("ensemble members must share one TSS library")
            if m.heads != first.heads:
                raise ValueError("ensemble members must all have (or all lack) the fall and gain heads")
        self.members = nn.ModuleList(members)
        self.register_buffer("sequences", first.sequences.clone())
        self.nominal_index, self.heads = first.nominal_index, first.heads
        self.fall_cost = first.fall_cost
        self.context_dims = [m.context_dim for m in members]
        self.context_dim = sum(self.context_dims)
        self.class_names = first.class_names
        self.fusion = None  # no single vision part in the joint context (replay's vision-only analysis skips it)
        # load_model sets the ensemble's own rule
        self.margin, self.hold, self.speedup_after, self.speedup_cost = 0.0, False, 1, 0.0
        self.max_alpha_step: float | None = None

    @property
    def device(self) -> torch.device:
        return self.sequences.device

    @property
    def vision_dims(self) -> list[int]:
        """Where each member's c_t lies in the joint context (the paradox study's vision-only centroids)."""
        dims, offset = [], 0
        for member, width in zip(self.members, self.context_dims, strict=True):
            dims += [offset + i for i in member.vision_dims]
            offset += width
        return dims

    def context(self, batch: dict[str, torch.Tensor], mask_exteroception: torch.Tensor | bool | None = None
                ) -> torch.Tensor:
        """The members' contexts S_hat, concatenated [B, sum of their widths]."""
        return torch.cat([m.context(batch, mask_exteroception) for m in self.members], dim=-1)

    def predict(self, context: torch.Tensor) -> dict[str, torch.Tensor]:
        """The members' mean ``score`` and ``advantage``; ``fall_logit`` of their mean fall probability."""
        outs = [m.predict(c) for m, c in zip(self.members, context.split(self.context_dims, dim=-1), strict=True)]
        mean = {"score": torch.stack([o["score"] for o in outs]).mean(0)}
        if self.heads:
            mean["advantage"] = torch.stack([o["advantage"] for o in outs]).mean(0)
            prob = torch.stack([torch.sigmoid(o["fall_logit"]) for o in outs]).mean(0)
            mean["fall_logit"] = torch.logit(prob, eps=1e-6)
        return mean

    def score(self, context: torch.Tensor) -> torch.Tensor:
        return self.predict(context)["score"]

    def forward(self, batch: dict[str, torch.Tensor], mask_exteroception: torch.Tensor | bool | None = None
                ) -> torch.Tensor:
        return self.score(self.context(batch, mask_exteroception))

    def choose(self, context: torch.Tensor, margin: float | None = None, keep: torch.Tensor | None = None,
               gate: float | None = None, fall_cost: float | None = None
               ) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """As :meth:`CARTModule.choose`, on the members' mean outputs."""
        out = self.predict(context)
        return apply_rule(self, out, margin, keep, gate, fall_cost), out

    def decide(self, context: torch.Tensor, margin: float | None = None) -> torch.Tensor:
        return self.choose(context, margin)[0]
