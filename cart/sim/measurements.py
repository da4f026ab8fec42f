"""Per-tick physical measurements: pure functions of the physics state.

Both the rollout cost (cart.data) and the episode metrics (cart.eval) use these, so
neither re-derives them.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from cart.sim.robot import RobotLayout


def base_rpy(data: mujoco.MjData, layout: RobotLayout) -> np.ndarray:
    """Roll, pitch, yaw (rad, ZYX convention) of the trunk."""
    r = data.xmat[layout.trunk_body]
    return np.array([math.atan2(r[7], r[8]), -math.asin(max(-1.0, min(1.0, r[6]))), math.atan2(r[3], r[0])])


def base_angular_velocity(data: mujoco.MjData, layout: RobotLayout) -> np.ndarray:
    """Roll, pitch, yaw rates (rad/s) in the trunk frame (what an IMU gyro reads)."""
    return data.qvel[layout.free_dof + 3:layout.free_dof + 6].copy()


def base_velocity_yaw_frame(data: mujoco.MjData, layout: RobotLayout) -> np.ndarray:
    """Horizontal base velocity (2,) in the yaw-aligned frame, where commands live."""
    vel = data.qvel[layout.free_dof:layout.free_dof + 3][None]
    return yaw_frame_velocity_batch(vel, data.xmat[layout.trunk_body].reshape(1, 3, 3))[0]


def trunk_motion_batch(datas: list[mujoco.MjData], layout: RobotLayout) -> tuple[np.ndarray, np.ndarray]:
    """Trunk rotations (N, 3, 3) and world base velocities (N, 3) of N robots."""
    b, f = layout.trunk_body, layout.free_dof
    return (np.stack([d.xmat[b] for d in datas]).reshape(-1, 3, 3), np.stack([d.qvel[f:f + 3] for d in datas]))


def yaw_frame_velocity_batch(vel: np.ndarray, rot: np.ndarray) -> np.ndarray:
    """:func:`base_velocity_yaw_frame` for stacked world velocities (N, 3) and trunk rotations (N, 3, 3)."""
    yaw = np.arctan2(rot[:, 1, 0], rot[:, 0, 0])
    c, s = np.cos(yaw), np.sin(yaw)
    return np.stack([c * vel[:, 0] + s * vel[:, 1], -s * vel[:, 0] + c * vel[:, 1]], axis=1)


def projected_gravity(data: mujoco.MjData, layout: RobotLayout) -> np.ndarray:
    """Unit gravity direction in the trunk frame."""
    return -data.xmat[layout.trunk_body][6:9].copy()


def stance_mask(data: mujoco.MjData, layout: RobotLayout, threshold: float = 1.0) -> np.ndarray:
    """Feet whose touch sensor carries more than ``threshold`` N."""
    return data.sensordata[layout.touch_adr] > threshold


def contact_point_velocity(data: mujoco.MjData, layout: RobotLayout) -> np.ndarray:
    """Horizontal velocity (4, 2) of each foot's lowest point, the contact point.

    A sphere foot that rolls has a moving centre but a resting contact point, so slip is
    measured at the contact: v_centre + omega x (-r z) = (vx - r wy, vy + r wx).
    """
    return _contact_velocity(data.sensordata[layout.foot_vel_index], layout)


def _contact_velocity(v: np.ndarray, layout: RobotLayout) -> np.ndarray:
    """(..., 4, 2) from foot sensor rows (..., 4, 6): linvel xyz, angvel xyz."""
    r = layout.kinematics.foot_radius
    out = v[..., :2].copy()
    out[..., 0] -= r * v[..., 4]
    out[..., 1] += r * v[..., 3]
    return out


def stance_slip_speed(data: mujoco.MjData, layout: RobotLayout, threshold: float = 1.0) -> np.ndarray:
    """Tangential contact-point speed (4,) of stance feet, zero for feet in the air."""
    return stance_slip_speed_batch(data.sensordata[None], layout, threshold)[0]


def stance_slip_speed_batch(sensordata: np.ndarray, layout: RobotLayout, threshold: float = 1.0) -> np.ndarray:
    """:func:`stance_slip_speed` for stacked ``sensordata`` rows (N, nsensordata): (N, 4)."""
    v = _contact_velocity(sensordata[:, layout.foot_vel_index], layout)
    speed = np.sqrt(v[..., 0] * v[..., 0] + v[..., 1] * v[..., 1])
    return speed * (sensordata[:, layout.touch_adr] > threshold)


def joint_torques(data: mujoco.MjData, layout: RobotLayout) -> np.ndarray:
    return data.actuator_force[layout.actuators].copy()


def torque_effort(data: mujoco.MjData, layout: RobotLayout) -> float:
    """||tau||^2 over the twelve leg actuators."""
    return float(torque_effort_batch(data.actuator_force[None], layout)[0])


def torque_effort_batch(actuator_force: np.ndarray, layout: RobotLayout) -> np.ndarray:
    """:func:`torque_effort` for stacked ``actuator_force`` rows (N, nu): (N,)."""
    tau = actuator_force[:, layout.actuators]
    return (tau * tau).sum(axis=1)


def fell_batch(datas: list[mujoco.MjData], layout: RobotLayout, rot: np.ndarray, height: np.ndarray,
               min_height: float, max_tilt_cos: float) -> np.ndarray:
    """:func:`fell` for a batch: trunk rotations (N, 3, 3), base heights above ground (N,)."""
    out = (rot[:, 2, 2] < max_tilt_cos) | (height < min_height)
    mask = layout.fall_mask
    for i, d in enumerate(datas):
        if not out[i] and d.ncon:
            out[i] = mask[d.contact.geom[:d.ncon]].any()
    return out


def fell(data: mujoco.MjData, layout: RobotLayout, ground_height: float, min_height: float,
         max_tilt_cos: float) -> bool:
    """Trunk or knee touching the ground, too much tilt, or too low above the ground."""
    rot = data.xmat[layout.trunk_body].reshape(1, 3, 3)
    height = np.array([data.qpos[layout.free_qpos + 2] - ground_height])
    return bool(fell_batch([data], layout, rot, height, min_height, max_tilt_cos)[0])
