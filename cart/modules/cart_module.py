"""CARTModule: context S_hat = [c_t; z_p] from the encoders present, TSS scores for all K.

Encoders arrive built (any may be None: the ablations switch them off); fusion,
sequence encoder and scorer arrive as partials and get their widths here, from what is
present, never from a hand-kept constant.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable

import lightning as L
import torch
from torch import nn

from cart.modules.encoder_base import Encoder
from cart.modules.losses import LOSSES, STANDARDISE, fall_loss, gain_loss, rollout_loss
from cart.modules.ranking import selection_metrics
from cart.modules.selection import apply_rule, select

LOSS_KEYS = ("kind", "temperature", "margin", "standardise", "fall_weight", "gain_weight", "gain_scale")


class CARTModule(L.LightningModule):
    def __init__(self, sequences: torch.Tensor, nominal_index: int, visual: Encoder | None = None,
                 mesh: Encoder | None = None, proprio: Encoder | None = None,
                 fusion: Callable[..., nn.Module] | None = None,
                 sequence_encoder: Callable[..., nn.Module] | None = None,
                 scorer: Callable[..., nn.Module] | None = None,
                 optimizer: Callable[..., torch.optim.Optimizer] | None = None,
                 loss: dict | None = None, ext_dropout: float = 0.2, seed: int = 0,
                 class_names: dict[str, list[str]] | None = None, fall_cost: float = 5.0) -> None:
        super().__init__()
        self.visual, self.mesh, self.proprio = visual, mesh, proprio
        extero = [e for e in (visual, mesh) if e is not None]
        if not extero and proprio is None:
            raise ValueError("model: every encoder is switched off; keep at least one of visual, mesh, proprio")
        self.fusion = fusion(in_dims=[e.out_dim for e in extero]) if extero and fusion is not None else None
        self.context_dim = (self.fusion.out_dim if self.fusion is not None else 0) + \
            (proprio.out_dim if proprio is not None else 0)
        self.register_buffer("sequences", torch.as_tensor(sequences, dtype=torch.float32))
        self.nominal_index = int(nominal_index)
        self.sequence_encoder = sequence_encoder(seq_len=self.sequences.shape[1])
        self.loss_cfg = {"kind": "listwise", "temperature": 0.5, "margin": 0.1, "standardise": "plain",
                         "fall_weight": 0.0, "gain_weight": 0.0, "gain_scale": 0.1, **(loss or {})}
        unknown = [k for k in self.loss_cfg if k not in LOSS_KEYS]
        if unknown:
            raise ValueError(f"model.loss.{unknown[0]}: unknown; allowed keys: {', '.join(LOSS_KEYS)}")
        for key, allowed in (("kind", LOSSES), ("standardise", STANDARDISE)):
            if self.loss_cfg[key] not in allowed:
                raise ValueError(f"model.loss.{key}={self.loss_cfg[key]!r}: allowed: {', '.join(allowed)}")
        # the fall and gain heads exist when they are trained; selection then uses them
        self.heads = self.loss_cfg["fall_weight"] > 0 or self.loss_cfg["gain_weight"] > 0
        self.scorer = scorer(context_dim=self.context_dim, sequence_dim=self.sequence_encoder.out_dim,
                             outputs=3 if self.heads else 1)
        self.fall_cost = float(fall_cost)  # J of a fall (cost.fall_penalty): weighs predicted fall risk
        self.margin = 0.0  # do-no-harm margin in J units; load_model sets the one chosen on validation
        self.hold = False  # whether that margin protects the command applied now (the rule it was chosen under)
        self.speedup_after = 1  # decisions a faster command must be chosen in a row (load_model: the stored one)
        self.speedup_cost = 0.0  # J a faster command must promise over the one applied now (load_model: stored)
        self.max_alpha_step: float | None = None  # the most alpha may change per decision; None: no limit
        self.optimizer_factory = optimizer
        self.ext_dropout = float(ext_dropout)
        self._generator = torch.Generator().manual_seed(int(seed))
        self.class_names = class_names or {}
        self._val: dict[str, list[torch.Tensor]] = defaultdict(list)

    # -- context and scores -----------------------------------------------------------
    def context(self, batch: dict[str, torch.Tensor], mask_exteroception: torch.Tensor | bool | None = None
                ) -> torch.Tensor:
        """S_hat = [c_t; z_p]; where ``mask_exteroception`` is true, c_t is zero (blind)."""
        parts = []
        if self.fusion is not None:
            tokens = [e.embed(batch) for e in (self.visual, self.mesh) if e is not None]
            c = self.fusion(tokens)
            if mask_exteroception is not None:
                mask = torch.as_tensor(mask_exteroception, device=c.device, dtype=torch.bool)
                c = torch.where(mask.reshape(-1, 1) if mask.dim() else mask, torch.zeros_like(c), c)
            parts.append(c)
        if self.proprio is not None:
            parts.append(self.proprio.embed(batch))
        return torch.cat(parts, dim=-1)

    def forward(self, batch: dict[str, torch.Tensor], mask_exteroception: torch.Tensor | bool | None = None
                ) -> torch.Tensor:
        """Scores [B, K] of every library sequence (higher is better)."""
        return self.score(self.context(batch, mask_exteroception))

    @property
    def vision_dims(self) -> list[int]:
        """Where c_t lies in S_hat = [c_t; z_p] (empty without exteroception)."""
        return [] if self.fusion is None else list(range(self.fusion.out_dim))

    def score(self, context: torch.Tensor) -> torch.Tensor:
        """Ranking scores [B, K] of every library sequence given contexts S_hat [B, context_dim]."""
        return self.predict(context)["score"]

    def predict(self, context: torch.Tensor) -> dict[str, torch.Tensor]:
        """Per candidate [B, K]: ``score``; with the heads also ``fall_logit`` and ``advantage``
        (predicted J_k - J_nominal, J units)."""
        out = self.scorer(context, self.sequence_encoder(self.sequences))
        if not self.heads:
            return {"score": out}
        return {"score": out[..., 0], "fall_logit": out[..., 1], "advantage": out[..., 2]}

    def decide(self, context: torch.Tensor, margin: float | None = None) -> torch.Tensor:
        """Chosen library index per sample [B] (cart.modules.selection; margin: the model's own)."""
        return self.choose(context, margin)[0]

    def choose(self, context: torch.Tensor, margin: float | None = None, keep: torch.Tensor | None = None,
               gate: float | None = None, fall_cost: float | None = None
               ) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """:meth:`decide` and the per-candidate outputs it decided from (:meth:`predict`);
        ``keep``: the candidate the margin protects per sample (default: the nominal); ``gate``:
        the fall probability of it above which the rule may leave it (default: no gate);
        ``fall_cost``: J of a predicted fall (default: the model's own)."""
        out = self.predict(context)
        return apply_rule(self, out, margin, keep, gate, fall_cost), out

    # -- training ---------------------------------------------------------------------
    def _loss(self, out: dict[str, torch.Tensor], batch: dict[str, torch.Tensor]) -> torch.Tensor:
        c, costs = self.loss_cfg, batch["costs"]
        loss = rollout_loss(c["kind"], out["score"], costs, c["temperature"], c["margin"], batch.get("fell"),
                            c["standardise"])
        if self.heads:
            loss = loss + c["fall_weight"] * fall_loss(out["fall_logit"], batch["fell"]) + \
                c["gain_weight"] * gain_loss(out["advantage"], costs, self.nominal_index, c["gain_scale"])
        return loss

    def training_step(self, batch: dict[str, torch.Tensor], batch_idx: int) -> torch.Tensor:
        b = batch["costs"].shape[0]
        # Exteroception dropout: the blind context [0; z_p] must stay useful.
        mask = torch.rand(b, generator=self._generator) < self.ext_dropout
        loss = self._loss(self.predict(self.context(batch, mask.to(self.device))), batch)
        self.log("train/loss", loss, prog_bar=True, batch_size=b)
        return loss

    def _evaluate(self, batch: dict[str, torch.Tensor], stage: str) -> None:
        out = self.predict(self.context(batch))
        b = out["score"].shape[0]
        self.log(f"{stage}/loss", self._loss(out, batch), batch_size=b)
        chosen = select(out, self.nominal_index, 0.0, self.fall_cost)  # the decision rule, margin 0
        for name, value in selection_metrics(out["score"], batch["costs"], self.nominal_index, batch["fell"],
                                             chosen).items():
            self._val[name].append(value.detach().cpu())
        self._val["physical"].append(batch["physical"].cpu())

    def validation_step(self, batch: dict[str, torch.Tensor], batch_idx: int) -> None:
        self._evaluate(batch, "val")

    def test_step(self, batch: dict[str, torch.Tensor], batch_idx: int) -> None:
        self._evaluate(batch, "test")

    def _log_epoch(self, stage: str) -> None:
        if not self._val:
            return
        m = {k: torch.cat(v) for k, v in self._val.items()}
        self._val.clear()
        self.log_dict(ranking_log(m, self.class_names.get("physical", []), stage), sync_dist=True)

    def on_validation_epoch_end(self) -> None:
        self._log_epoch("val")

    def on_test_epoch_end(self) -> None:
        self._log_epoch("test")

    def configure_optimizers(self) -> torch.optim.Optimizer:
        factory = self.optimizer_factory or (lambda params: torch.optim.Adam(params, lr=1e-3))
        return factory(self.parameters())


def ranking_log(m: dict[str, torch.Tensor], physical_names: list[str], stage: str) -> dict[str, float]:
    """Overall and per-physical-class means; regret also relative to the nominal's."""
    out: dict[str, float] = {}
    groups = {"": torch.ones_like(m["physical"], dtype=torch.bool)}
    for i, name in enumerate(physical_names):
        if (m["physical"] == i).any():
            groups[f"/{name}"] = m["physical"] == i
    for suffix, sel in groups.items():
        for key in ("top1", "regret", "spearman", "nominal_regret", "random_regret", "fall_regret", "choice_falls",
                    "nominal_falls"):
            out[f"{stage}/{key}{suffix}"] = float(m[key][sel].mean())
        nominal = m["nominal_regret"][sel].mean()
        out[f"{stage}/regret_vs_nominal{suffix}"] = float(m["regret"][sel].mean() / (nominal + 1e-9))
        where = sel & m["nominal_falls"].bool()  # the states where the nominal command falls
        out[f"{stage}/regret_where_nominal_falls{suffix}"] = float(m["regret"][where].mean()) if where.any() \
            else float("nan")
    return out
