"""Snapshot and restore of physics plus controller state, for branching what-if rollouts.

The physics snapshot is a full ``MjData`` copy, not just the integration state: after
``mj_step`` the derived fields (poses, sensors) that the controller reads belong to the
start of the last step, and recomputing them with ``mj_forward`` on restore would shift
the trajectory. A copy makes the restored branch bit-identical by construction.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import mujoco

from cart.sim.control.base import LowLevelController


@dataclass(frozen=True)
class Snapshot:
    physics: mujoco.MjData
    controller: Any


def take_snapshot(model: mujoco.MjModel, data: mujoco.MjData, controller: LowLevelController) -> Snapshot:
    copy = mujoco.MjData(model)
    mujoco.mj_copyData(copy, model, data)
    return Snapshot(copy, controller.get_state())


def restore_snapshot(model: mujoco.MjModel, data: mujoco.MjData, controller: LowLevelController,
                     snapshot: Snapshot) -> None:
    mujoco.mj_copyData(data, model, snapshot.physics)
    controller.set_state(snapshot.controller)
