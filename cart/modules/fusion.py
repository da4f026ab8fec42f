"""Attn(z_v, z_m) -> c_t: multi-head attention over the exteroceptive tokens, then aggregation.

Its input widths come from the encoders present (one token per encoder), so switching an
encoder off changes the fusion without a hand-kept constant. ``ConcatFusion`` is the
``no_attention`` ablation.
"""

from __future__ import annotations

import torch
from torch import nn


class AttentionFusion(nn.Module):
    def __init__(self, in_dims: list[int], dim: int = 256, heads: int = 4, out_dim: int = 256) -> None:
        super().__init__()
        if not in_dims:
            raise ValueError("AttentionFusion needs at least one exteroceptive encoder")
        self.out_dim = out_dim
        self.inputs = nn.ModuleList(nn.Identity() if d == dim else nn.Linear(d, dim) for d in in_dims)
        self.modality = nn.Parameter(torch.zeros(len(in_dims), dim))  # which token is which
        self.attn = nn.MultiheadAttention(dim, heads, batch_first=True)
        self.norm = nn.LayerNorm(dim)
        self.out = nn.Linear(dim, out_dim)

    def forward(self, tokens: list[torch.Tensor]) -> torch.Tensor:
        x = torch.stack([f(z) for f, z in zip(self.inputs, tokens, strict=True)], dim=1) + self.modality
        attended, _ = self.attn(x, x, x, need_weights=False)
        x = self.norm(x + attended)
        return self.out(x.mean(dim=1))


class ConcatFusion(nn.Module):
    def __init__(self, in_dims: list[int], out_dim: int = 256) -> None:
        super().__init__()
        if not in_dims:
            raise ValueError("ConcatFusion needs at least one exteroceptive encoder")
        self.out_dim = out_dim
        self.net = nn.Sequential(nn.Linear(sum(in_dims), out_dim), nn.ReLU(), nn.Linear(out_dim, out_dim))

    def forward(self, tokens: list[torch.Tensor]) -> torch.Tensor:
        return self.net(torch.cat(tokens, dim=-1))
