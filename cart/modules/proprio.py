"""f_p: the proprioceptive window (T, D) -> z_p (paper: a bidirectional LSTM, 256)."""

from __future__ import annotations

import torch
from torch import nn

from cart.modules.encoder_base import Encoder


class ProprioEncoder(Encoder):
    key = "proprio"

    def __init__(self, in_dim: int = 57, hidden: int = 128, out_dim: int = 256) -> None:
        super().__init__()
        self.out_dim = out_dim
        # Torques (tens of N m) sit next to contact flags (0/1): standardise each feature.
        self.norm = nn.BatchNorm1d(in_dim, affine=False)
        self.lstm = nn.LSTM(in_dim, hidden, batch_first=True, bidirectional=True)
        self.proj = nn.Identity() if 2 * hidden == out_dim else nn.Linear(2 * hidden, out_dim)

    def forward(self, window: torch.Tensor) -> torch.Tensor:
        b, t, d = window.shape
        x = self.norm(window.reshape(b * t, d)).reshape(b, t, d)
        _, (h, _) = self.lstm(x)  # h: (2, B, hidden), the last state of each direction
        return self.proj(torch.cat([h[0], h[1]], dim=-1))
