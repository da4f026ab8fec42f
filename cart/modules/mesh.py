"""f_m: the 128-d terrain geometry vector -> z_m (paper: a two-layer MLP to 256)."""

from __future__ import annotations

import torch
from torch import nn

from cart.modules.encoder_base import Encoder


class MeshEncoder(Encoder):
    key = "height_scan"

    def __init__(self, in_dim: int = 128, hidden: int = 256, out_dim: int = 256) -> None:
        super().__init__()
        self.out_dim = out_dim
        self.norm = nn.BatchNorm1d(in_dim, affine=False)  # heights are centimetres around -h0
        self.net = nn.Sequential(nn.Linear(in_dim, hidden), nn.ReLU(), nn.Linear(hidden, out_dim))

    def forward(self, scan: torch.Tensor) -> torch.Tensor:
        return self.net(self.norm(scan))
