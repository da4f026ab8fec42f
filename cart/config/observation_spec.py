"""The observation layout CART's model reads, as data: the single place the model's input
widths come from (``conf/model/cart.yaml`` interpolates them with ``${cart.input_width:...}``),
so a change of ``task.scan_rows`` or of the proprioceptive layout reaches the model by itself."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

PROPRIO_FIELDS = {  # name -> width; the order of one S_p row (cart.sim.observations.proprio_row)
    "joint_pos": 12, "joint_vel": 12, "joint_torque": 12, "base_angvel": 3, "projected_gravity": 3,
    "base_linvel": 3, "foot_contact": 4, "foot_slip": 4, "command": 4,
}
PROPRIO_DIM = sum(PROPRIO_FIELDS.values())
RGBD_CHANNELS = 4  # RGB + depth


def input_widths(task: Mapping) -> dict[str, int]:
    """Per encoder, the width of its input: RGB-D channels, height-scan points, one S_p row."""
    return {"visual": RGBD_CHANNELS, "mesh": int(task["scan_rows"]) * int(task["scan_cols"]),
            "proprio": PROPRIO_DIM}


def input_width(encoder: str, *, _root_) -> int:
    """OmegaConf resolver ``${cart.input_width:mesh}``: the width from the config's ``task``."""
    widths = input_widths(_root_.task)
    if encoder not in widths:
        raise ValueError(f"cart.input_width: unknown encoder {encoder!r}; allowed: {', '.join(widths)}")
    return widths[encoder]


def scan_grid(rows: int, cols: int, length: float, width: float, behind: float) -> np.ndarray:
    """Scan points (rows*cols, 2) in the yaw frame: rows along +x from -behind, cols across."""
    xs = np.linspace(-behind, length - behind, rows)
    ys = np.linspace(-width / 2, width / 2, cols)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    return np.stack([gx.ravel(), gy.ravel()], axis=1)
