"""A linear probe: does an encoder's embedding carry the terrain class? (Encoder frozen.)"""

from __future__ import annotations

import lightning as L
import torch
import torch.nn.functional as F
from torch import nn

from cart.modules.encoder_base import Encoder


class LinearProbe(L.LightningModule):
    """Trains a linear classifier of ``target`` ("visual" or "physical" class) on ``encoder``."""

    def __init__(self, encoder: Encoder, num_classes: int, target: str = "physical", lr: float = 1e-2) -> None:
        super().__init__()
        self.encoder = encoder.eval().requires_grad_(False)
        self.head = nn.Linear(encoder.out_dim, num_classes)
        self.target, self.lr = target, lr

    def forward(self, batch: dict[str, torch.Tensor]) -> torch.Tensor:
        with torch.no_grad():
            z = self.encoder.embed(batch)
        return self.head(z)

    def training_step(self, batch: dict[str, torch.Tensor], batch_idx: int) -> torch.Tensor:
        loss = F.cross_entropy(self(batch), batch[self.target])
        self.log("probe/loss", loss, batch_size=len(loss.reshape(-1)))
        return loss

    def validation_step(self, batch: dict[str, torch.Tensor], batch_idx: int) -> None:
        accuracy = (self(batch).argmax(-1) == batch[self.target]).float().mean()
        self.log("probe/accuracy", accuracy, batch_size=batch[self.target].shape[0])

    def configure_optimizers(self) -> torch.optim.Optimizer:
        return torch.optim.Adam(self.head.parameters(), lr=self.lr)

    def train(self, mode: bool = True) -> LinearProbe:
        super().train(mode)
        self.encoder.eval()  # frozen, BatchNorm statistics included
        return self
