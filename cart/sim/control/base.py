"""The base-command interface between a high-level policy and a low-level controller."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import mujoco
import numpy as np


@dataclass(frozen=True)
class BaseCommand:
    """Desired base motion: velocities in the yaw-aligned base frame, height above ground."""

    vx: float = 0.0
    vy: float = 0.0
    yaw_rate: float = 0.0
    body_height: float = 0.5


class LowLevelController(Protocol):
    """Turns a :class:`BaseCommand` into actuator controls, once per control tick (50 Hz).

    Implementations keep whatever gait state they need and expose it through
    ``get_state``/``set_state`` so a rollout can branch from a snapshot and come back.
    """

    control_dt: float

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData) -> None: ...

    def compute(self, data: mujoco.MjData, command: BaseCommand) -> np.ndarray:
        """Write and return ``data.ctrl`` for the next control interval."""
        ...

    def get_state(self) -> Any: ...

    def set_state(self, state: Any) -> None: ...
