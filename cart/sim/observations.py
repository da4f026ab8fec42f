"""Observation functions for CART's three modalities: pure functions of the physics state.

``S_m`` is a yaw-aligned height scan read from the course's exact raster; ``S_p`` rows are
one control tick of proprioception each (the task stacks 0.4 s of them).
"""

from __future__ import annotations

import mujoco
import numpy as np

from cart.config.observation_spec import PROPRIO_DIM, PROPRIO_FIELDS, scan_grid  # noqa: F401  (re-exported)
from cart.logs.log_observations import scan_points_world  # one arithmetic for live S_m and log replay
from cart.sim import measurements as meas
from cart.sim.control.base import BaseCommand
from cart.sim.robot import RobotLayout
from cart.sim.terrain.course import TerrainCourse


def reference_velocity(data: mujoco.MjData, layout: RobotLayout, speed: float, heading_gain: float,
                       lateral_gain: float) -> tuple[float, float, float]:
    """v_ref toward the goal (+x) in the yaw frame, steering back onto the centre line y=0.

    Returns (vx, vy, yaw_rate): the reference speed along the desired heading, expressed
    in the robot's yaw frame, and a yaw rate proportional to the heading error.
    """
    rot = data.xmat[layout.trunk_body].reshape(1, 3, 3)
    y = data.qpos[layout.free_qpos + 1:layout.free_qpos + 2]
    v = reference_velocity_batch(y, rot, speed, heading_gain, lateral_gain)[0]
    return float(v[0]), float(v[1]), float(v[2])


def reference_velocity_batch(y: np.ndarray, rot: np.ndarray, speed: float, heading_gain: float,
                             lateral_gain: float) -> np.ndarray:
    """:func:`reference_velocity` for base y (N,) and trunk rotations (N, 3, 3): (N, 3).

    The one-robot version calls this, so a branch rollout and the executed trajectory
    compute commands with the same arithmetic.
    """
    yaw = np.arctan2(rot[:, 1, 0], rot[:, 0, 0])
    err = np.arctan(-lateral_gain * y) - yaw
    err = (err + np.pi) % (2 * np.pi) - np.pi
    return np.stack([speed * np.cos(err), speed * np.sin(err), heading_gain * err], axis=1)


def high_level_command(data: mujoco.MjData, layout: RobotLayout, speed: float, heading_gain: float,
                       lateral_gain: float, h0: float, alpha: float,
                       dh: float) -> tuple[BaseCommand, tuple[float, float]]:
    """CART's command for (alpha, dh): v_cmd = alpha * v_ref, h_cmd = h0 + dh (and v_ref's xy)."""
    vx, vy, wz = reference_velocity(data, layout, speed, heading_gain, lateral_gain)
    return BaseCommand(alpha * vx, alpha * vy, wz, h0 + dh), (vx, vy)


def height_scan(data: mujoco.MjData, layout: RobotLayout, course: TerrainCourse, grid: np.ndarray) -> np.ndarray:
    """Ground height at the scan points relative to the base (negative below it), float32."""
    q = layout.free_qpos
    xy = scan_points_world(data.qpos[q:q + 3], data.xmat[layout.trunk_body].reshape(3, 3), grid)
    return (course.height_at(xy[:, 0], xy[:, 1]) - data.qpos[q + 2]).astype(np.float32)


def proprio_row(data: mujoco.MjData, layout: RobotLayout, command: np.ndarray) -> np.ndarray:
    """One tick of proprioception (PROPRIO_DIM,), float32, in PROPRIO_FIELDS order."""
    r = data.xmat[layout.trunk_body].reshape(3, 3)
    lin_local = r.T @ data.qvel[layout.free_dof:layout.free_dof + 3]
    return np.concatenate([
        data.qpos[layout.joint_qpos], data.qvel[layout.joint_dof], data.actuator_force[layout.actuators],
        meas.base_angular_velocity(data, layout), meas.projected_gravity(data, layout), lin_local,
        meas.stance_mask(data, layout).astype(float), meas.stance_slip_speed(data, layout), command,
    ]).astype(np.float32)
