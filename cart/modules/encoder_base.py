"""What every encoder shares: an ``nn.Module`` with a known output width and batch key."""

from __future__ import annotations

import torch
from torch import nn


class Encoder(nn.Module):
    """An ``nn.Module`` mapping one modality to an embedding of width ``out_dim``.

    A plain ``nn.Module``, not a LightningModule: it has no training loop of its own. Hydra
    composes it into :class:`cart.modules.cart_module.CARTModule`, which trains it; a
    :class:`cart.modules.probe.LinearProbe` trains a probe on any one of them alone.
    """

    out_dim: int
    key: str  # the batch entry it reads

    def embed(self, batch: dict[str, torch.Tensor]) -> torch.Tensor:
        return self(batch[self.key])
