"""g(z_xi, S_hat): scores every candidate of every sample in one batched pass."""

from __future__ import annotations

import lightning as L
import torch
from torch import nn


class Scorer(L.LightningModule):
    def __init__(self, context_dim: int, sequence_dim: int, hidden: int = 256) -> None:
        super().__init__()
        self.net = nn.Sequential(nn.Linear(context_dim + sequence_dim, hidden), nn.ReLU(),
                                 nn.Linear(hidden, hidden), nn.ReLU(), nn.Linear(hidden, 1))

    def forward(self, context: torch.Tensor, z_xi: torch.Tensor) -> torch.Tensor:
        """context [B, C], z_xi [K, S] -> scores [B, K] (higher is better)."""
        b, k = context.shape[0], z_xi.shape[0]
        pairs = torch.cat([context[:, None, :].expand(b, k, -1), z_xi[None].expand(b, k, -1)], dim=-1)
        return self.net(pairs).squeeze(-1)
