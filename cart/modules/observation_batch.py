"""A live observation as the model's input batch: one place, so the live policy, the
aggregation rounds and log replay feed the model identically."""

from __future__ import annotations

import numpy as np
import torch


def observation_batch(obs: dict) -> dict[str, torch.Tensor]:
    """An episode's live observation (S_v, S_m, S_p) as a batch of one, as the DataModule yields them."""
    rgb = torch.from_numpy(obs["rgb"].astype(np.float32) / 255.0)
    depth = torch.from_numpy(obs["depth"].astype(np.float32))[None]
    return {"rgbd": torch.cat([rgb, depth])[None], "height_scan": torch.from_numpy(obs["height_scan"])[None],
            "proprio": torch.from_numpy(obs["proprio"])[None]}
