"""What every encoder shares: a LightningModule with a known output width."""

from __future__ import annotations

import lightning as L
import torch


class Encoder(L.LightningModule):
    """An ``nn.Module`` mapping one modality to an embedding of width ``out_dim``.

    Each encoder is a LightningModule of its own, so it can be tested, saved and probed
    alone (see :class:`cart.modules.probe.LinearProbe`).
    """

    out_dim: int
    key: str  # the batch entry it reads

    def embed(self, batch: dict[str, torch.Tensor]) -> torch.Tensor:
        return self(batch[self.key])
