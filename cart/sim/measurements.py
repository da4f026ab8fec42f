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
    r = data.xmat[layout.trunk_body]
    yaw = math.atan2(r[3], r[0])
    c, s = math.cos(yaw), math.sin(yaw)
    v = data.qvel[layout.free_dof:layout.free_dof + 2]
    return np.array([c * v[0] + s * v[1], -s * v[0] + c * v[1]])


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
    v = data.sensordata[layout.foot_vel_index]  # (4, 6): linvel xyz, angvel xyz
    r = layout.kinematics.foot_radius
    out = v[:, :2].copy()
    out[:, 0] -= r * v[:, 4]
    out[:, 1] += r * v[:, 3]
    return out


def stance_slip_speed(data: mujoco.MjData, layout: RobotLayout, threshold: float = 1.0) -> np.ndarray:
    """Tangential contact-point speed (4,) of stance feet, zero for feet in the air."""
    v = contact_point_velocity(data, layout)
    speed = np.sqrt(v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1])
    return speed * stance_mask(data, layout, threshold)


def joint_torques(data: mujoco.MjData, layout: RobotLayout) -> np.ndarray:
    return data.actuator_force[layout.actuators].copy()


def torque_effort(data: mujoco.MjData, layout: RobotLayout) -> float:
    """||tau||^2 over the twelve leg actuators."""
    tau = data.actuator_force[layout.actuators]
    return float(tau @ tau)


def fell(data: mujoco.MjData, layout: RobotLayout, ground_height: float, min_height: float,
         max_tilt_cos: float) -> bool:
    """Trunk or knee touching the ground, too much tilt, or too low above the ground."""
    r = data.xmat[layout.trunk_body]
    if r[8] < max_tilt_cos:
        return True
    if data.qpos[layout.free_qpos + 2] - ground_height < min_height:
        return True
    return bool(data.ncon and layout.fall_mask[data.contact.geom[:data.ncon]].any())
