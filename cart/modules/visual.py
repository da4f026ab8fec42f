"""f_v: RGB-D (4, H, W) -> z_v (paper: three conv layers, ReLU, adaptive pooling, linear to 256)."""

from __future__ import annotations

import torch
from torch import nn

from cart.modules.encoder_base import Encoder


class VisualEncoder(Encoder):
    key = "rgbd"

    def __init__(self, in_channels: int = 4, channels: tuple[int, ...] = (32, 64, 128), out_dim: int = 256,
                 depth_scale: float = 0.25) -> None:
        super().__init__()
        self.out_dim = out_dim
        # Depth in metres (0..depth_max) is scaled to about the range of the RGB channels.
        self.register_buffer("channel_scale", torch.tensor([1.0, 1.0, 1.0, depth_scale]).view(1, -1, 1, 1))
        layers: list[nn.Module] = []
        widths = (in_channels, *channels)
        for i, (cin, cout) in enumerate(zip(widths[:-1], widths[1:], strict=True)):
            layers += [nn.Conv2d(cin, cout, kernel_size=5 if i == 0 else 3, stride=2, padding=1), nn.ReLU()]
        self.conv = nn.Sequential(*layers, nn.AdaptiveAvgPool2d(1), nn.Flatten())
        self.proj = nn.Linear(channels[-1], out_dim)

    def forward(self, rgbd: torch.Tensor) -> torch.Tensor:
        return self.proj(self.conv(rgbd * self.channel_scale))
