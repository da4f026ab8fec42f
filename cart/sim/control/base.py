"""The base-command interface between a high-level policy and a low-level controller.

Everything the traversal task, the K-branch labeller and the evaluation call on a
controller is on :class:`LowLevelController`; the trot (``cart.sim.control.trot``) and any
learned policy implement it. A controller declares the command channels it accepts; a TSS
library that commands another channel is refused (:func:`check_library_channels`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import mujoco
import numpy as np

from cart.errors import ConfigError

# The order of a batched command row: (vx, vy, yaw_rate, body_height)
COMMAND_CHANNELS = ("vx", "vy", "yaw_rate", "body_height")


@dataclass(frozen=True)
class BaseCommand:
    """Desired base motion: velocities in the yaw-aligned base frame, height above ground."""

    vx: float = 0.0
    vy: float = 0.0
    yaw_rate: float = 0.0
    body_height: float = 0.5

    def as_row(self) -> np.ndarray:
        """(1, 4) in :data:`COMMAND_CHANNELS` order, as :meth:`LowLevelController.compute_batch` takes it."""
        return np.array([[self.vx, self.vy, self.yaw_rate, self.body_height]])


class BatchState(Protocol):
    """A controller's memory for N robots (N = 1 for the live one)."""

    def copy(self) -> BatchState: ...

    def repeat(self, n: int) -> BatchState:
        """n copies of a one-robot state, as a batch of n (the labeller's K branches)."""
        ...


@runtime_checkable
class LowLevelController(Protocol):
    """Turns a :class:`BaseCommand` into actuator controls, once per control tick (50 Hz).

    Implementations keep whatever gait or policy state they need and expose it through
    ``get_state``/``set_state`` so a rollout can branch from a snapshot and come back;
    ``compute_batch`` steps K branches with one call.
    """

    control_dt: float
    channels: tuple[str, ...]  # the subset of COMMAND_CHANNELS it follows; others are ignored

    def standing_pose(self, height: float) -> np.ndarray:
        """Joint angles (12,) of a level stand at base ``height``, to place the robot at reset."""
        ...

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData) -> None: ...

    def compute(self, data: mujoco.MjData, command: BaseCommand) -> np.ndarray:
        """Write and return ``data.ctrl`` for the next control interval."""
        ...

    def compute_batch(self, state: BatchState, datas: list[mujoco.MjData], commands: np.ndarray) -> None:
        """One tick for N robots: ``state`` (a :class:`BatchState` of N) advances in place and
        each ``datas[i]`` gets the controls for ``commands[i]`` ((N, 4), COMMAND_CHANNELS order)."""
        ...

    def get_state(self) -> BatchState: ...

    def set_state(self, state: BatchState) -> None: ...


def check_library_channels(sequences: np.ndarray, channels: tuple[str, ...], controller: str) -> None:
    """Refuse a TSS library whose (alpha, dh) sequences command a channel the controller lacks."""
    if "body_height" not in channels and np.any(sequences[..., 1] != 0.0):
        raise ConfigError(f"tss.dhs: the library commands body height, which controller {controller} does not "
                          f"accept (its channels: {', '.join(channels)}); use tss.dhs=[0.0]")
    if not {"vx", "vy"} <= set(channels) and np.any(sequences[..., 0] != 1.0):
        raise ConfigError(f"tss.alphas: the library scales the velocity command, which controller {controller} "
                          f"does not accept (its channels: {', '.join(channels)}); use tss.alphas=[1.0]")
