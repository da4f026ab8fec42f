"""g(z_xi, S_hat): scores every candidate of every sample in one batched pass."""

from __future__ import annotations

import torch
from torch import nn


class Scorer(nn.Module):
    """``outputs`` values per candidate: 1 (the ranking score) or 3 (score, fall logit,
    cost advantage over the nominal candidate), sharing one trunk."""

    def __init__(self, context_dim: int, sequence_dim: int, hidden: int = 256, outputs: int = 1) -> None:
        super().__init__()
        self.outputs = outputs
        self.net = nn.Sequential(nn.Linear(context_dim + sequence_dim, hidden), nn.ReLU(),
                                 nn.Linear(hidden, hidden), nn.ReLU(), nn.Linear(hidden, outputs))

    def forward(self, context: torch.Tensor, z_xi: torch.Tensor) -> torch.Tensor:
        """context [B, C], z_xi [K, S] -> [B, K] scores (higher is better), or [B, K, outputs]."""
        b, k = context.shape[0], z_xi.shape[0]
        pairs = torch.cat([context[:, None, :].expand(b, k, -1), z_xi[None].expand(b, k, -1)], dim=-1)
        out = self.net(pairs)
        return out.squeeze(-1) if self.outputs == 1 else out
