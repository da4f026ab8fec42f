"""Sensor-level noise on a copy of the simulator state: what a planner on a real robot knows.

A robot's state estimate is not the simulator's exact state: joint velocities come from
differentiated encoders, base rates from an IMU, base velocity from an estimator, and the
ground under the feet from a height map a few millimetres off. Planning from copies
perturbed this way (and averaging each candidate's cost over them) is the robust oracle;
labelling from them gives expected costs under that noise. Positions other than the base
height are left exact: encoders measure joint angles well.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from cart.sim.robot import RobotLayout


@dataclass(frozen=True)
class StateNoise:
    """Standard deviations of the perturbation of one state copy."""

    joint_vel: float = 0.05  # rad/s, per joint
    base_rate: float = 0.01  # rad/s, per axis of the base angular velocity
    base_vel: float = 0.005  # m/s, per axis of the base linear velocity
    height: float = 0.002  # m: the base relative to the ground (terrain-height error of a height map)

    def scaled(self, factor: float) -> StateNoise:
        return StateNoise(self.joint_vel * factor, self.base_rate * factor, self.base_vel * factor,
                          self.height * factor)

    @property
    def is_zero(self) -> bool:
        return not any((self.joint_vel, self.base_rate, self.base_vel, self.height))


def perturb(data: mujoco.MjData, layout: RobotLayout, noise: StateNoise, rng: np.random.Generator) -> None:
    """Add one draw of ``noise`` to ``data`` in place (the free joint's dofs are lin 0-2, ang 3-5)."""
    v, q = layout.free_dof, layout.free_qpos
    data.qvel[layout.joint_dof] += rng.normal(0.0, noise.joint_vel, len(layout.joint_dof))
    data.qvel[v:v + 3] += rng.normal(0.0, noise.base_vel, 3)
    data.qvel[v + 3:v + 6] += rng.normal(0.0, noise.base_rate, 3)
    data.qpos[q + 2] += rng.normal(0.0, noise.height)
