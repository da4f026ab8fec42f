"""xi_i -> z_xi: embeds a candidate (alpha, dh) sequence."""

from __future__ import annotations

import torch
from torch import nn


class SequenceEncoder(nn.Module):
    def __init__(self, seq_len: int, hidden: int = 64, out_dim: int = 64) -> None:
        super().__init__()
        self.out_dim = out_dim
        # Centre the commands on the nominal (alpha 1, dh 0) and bring dh (cm) to alpha's scale.
        self.register_buffer("offset", torch.tensor([1.0, 0.0]))
        self.register_buffer("scale", torch.tensor([1.0, 20.0]))
        self.net = nn.Sequential(nn.Linear(2 * seq_len, hidden), nn.ReLU(), nn.Linear(hidden, out_dim))

    def forward(self, sequences: torch.Tensor) -> torch.Tensor:
        """[K, seq_len, 2] -> [K, out_dim]."""
        x = (sequences - self.offset) * self.scale
        return self.net(x.flatten(1))
