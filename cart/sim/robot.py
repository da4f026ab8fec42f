"""A robot's spec from its config, and the indices that locate it in a compiled model."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from cart.config.schema import LEGS, RobotConfig
from cart.errors import ConfigError
from cart.sim.instrumentation import CAMERA_NAME, IMU_SITE, RobotNames, actuator_name, foot_site
from cart.sim.robot_builder import build_robot_spec, robot_names
from cart.sim.robot_mjcf import load_mjcf_robot

ROBOT_SOURCES = ("builtin", "mjcf")


def make_robot_spec(cfg: RobotConfig) -> mujoco.MjSpec:
    if cfg.source == "builtin":
        return build_robot_spec(cfg)
    if cfg.source == "mjcf":
        return load_mjcf_robot(cfg)
    raise ConfigError(f"robot.source: {cfg.source!r}; allowed: {', '.join(ROBOT_SOURCES)}")


@dataclass(frozen=True)
class LegKinematics:
    """Per-leg geometry in the trunk frame at zero joint angles, read off the model.

    ``hip`` is the abad axis point, ``lateral`` the signed abad-to-leg-plane offset, and
    the thigh and shank are planar vectors of length ``l1``/``l2`` whose angles from
    straight down (positive backward) at zero joint angles are ``beta1``/``beta2``.
    """

    hip: np.ndarray  # (4, 3)
    lateral: np.ndarray  # (4,)
    l1: np.ndarray
    l2: np.ndarray
    beta1: np.ndarray
    beta2: np.ndarray
    knee_sign: np.ndarray
    foot_radius: np.ndarray


@dataclass(frozen=True)
class RobotLayout:
    """Addresses of the robot's state, actuators and sensors in one compiled model."""

    free_qpos: int  # start of the free joint's 7 qpos
    free_dof: int  # start of its 6 dofs
    trunk_body: int
    joint_qpos: np.ndarray  # (12,) leg order FL FR HL HR, joints abad hip knee
    joint_dof: np.ndarray
    actuators: np.ndarray
    foot_geoms: np.ndarray  # (4,)
    foot_sites: np.ndarray
    touch_adr: np.ndarray  # sensordata index of each foot's touch sensor
    foot_linvel_adr: np.ndarray  # first of 3
    foot_angvel_adr: np.ndarray
    gyro_adr: int
    accel_adr: int
    fall_geoms: np.ndarray
    fall_mask: np.ndarray  # (ngeom,) bool: fall_geoms as a lookup table (the fall check runs every tick)
    foot_vel_index: np.ndarray  # (4, 6) sensordata indices: foot site linvel xyz, angvel xyz
    camera: int
    mass: float
    kinematics: LegKinematics


def _id(model: mujoco.MjModel, obj: mujoco.mjtObj, name: str, key: str) -> int:
    i = mujoco.mj_name2id(model, obj, name)
    if i < 0:
        raise ConfigError(f"{key}: no element named {name!r} in the compiled model")
    return i


def resolve_layout(model: mujoco.MjModel, cfg: RobotConfig, prefix: str = "") -> RobotLayout:
    """Find the robot (its names prefixed by ``prefix``, e.g. ``anymal/``) in ``model``."""
    names: RobotNames = robot_names(cfg)
    J, G, S, A, B = (mujoco.mjtObj.mjOBJ_JOINT, mujoco.mjtObj.mjOBJ_GEOM, mujoco.mjtObj.mjOBJ_SITE,
                     mujoco.mjtObj.mjOBJ_ACTUATOR, mujoco.mjtObj.mjOBJ_BODY)
    trunk = _id(model, B, prefix + names.trunk_body, "robot.trunk_body")
    free = [j for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
    if not free:
        raise ConfigError("robot: the compiled model has no free joint for the base")
    joints = [_id(model, J, prefix + jn, f"robot.legs.{leg}.joints") for leg in LEGS for jn in names.legs[leg][0]]
    sensor = lambda n: int(model.sensor_adr[_id(model, mujoco.mjtObj.mjOBJ_SENSOR, prefix + n, "sensor")])  # noqa: E731
    fall_geoms = _fall_geoms(model, trunk, [_id(model, G, prefix + g, "robot.fall_geoms") for g in names.fall_geoms])
    fall_mask = np.zeros(model.ngeom, dtype=bool)
    fall_mask[fall_geoms] = True
    linvel = np.array([sensor(f"{leg}_foot_linvel") for leg in LEGS])
    angvel = np.array([sensor(f"{leg}_foot_angvel") for leg in LEGS])
    layout = RobotLayout(
        free_qpos=int(model.jnt_qposadr[free[0]]),
        free_dof=int(model.jnt_dofadr[free[0]]),
        trunk_body=trunk,
        joint_qpos=model.jnt_qposadr[joints].astype(int),
        joint_dof=model.jnt_dofadr[joints].astype(int),
        actuators=np.array([_id(model, A, prefix + actuator_name(leg, i), "actuator")
                            for leg in LEGS for i in range(3)]),
        foot_geoms=np.array([_id(model, G, prefix + names.legs[leg][1], "foot_geom") for leg in LEGS]),
        foot_sites=np.array([_id(model, S, prefix + foot_site(leg), "foot_site") for leg in LEGS]),
        touch_adr=np.array([sensor(f"{leg}_touch") for leg in LEGS]),
        foot_linvel_adr=linvel,
        foot_angvel_adr=angvel,
        gyro_adr=sensor(f"{IMU_SITE}_gyro"),
        accel_adr=sensor(f"{IMU_SITE}_accel"),
        fall_geoms=fall_geoms,
        fall_mask=fall_mask,
        foot_vel_index=np.concatenate([linvel[:, None] + np.arange(3), angvel[:, None] + np.arange(3)], axis=1),
        camera=_id(model, mujoco.mjtObj.mjOBJ_CAMERA, prefix + CAMERA_NAME, "camera"),
        mass=float(model.body_subtreemass[trunk]),
        kinematics=_leg_kinematics(model, cfg, names, prefix),
    )
    return layout


def _fall_geoms(model: mujoco.MjModel, trunk: int, named: list[int]) -> np.ndarray:
    """Named fall geoms plus every colliding geom of the trunk: trunk contact is a fall."""
    on_trunk = [g for g in range(model.ngeom)
                if model.geom_bodyid[g] == trunk and (model.geom_contype[g] or model.geom_conaffinity[g])]
    return np.array(sorted(set(named) | set(on_trunk)), dtype=int)


def _leg_kinematics(model: mujoco.MjModel, cfg: RobotConfig, names: RobotNames, prefix: str) -> LegKinematics:
    data = mujoco.MjData(model)
    data.qpos[:] = model.qpos0  # zero leg angles: legs straight down
    mujoco.mj_kinematics(model, data)
    trunk = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, prefix + names.trunk_body)
    rot, origin = data.xmat[trunk].reshape(3, 3), data.xpos[trunk]
    to_trunk = lambda p: rot.T @ (p - origin)  # noqa: E731
    hip, lateral, l1, l2, b1, b2, radius = [], [], [], [], [], [], []
    for leg in LEGS:
        jids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, prefix + n) for n in names.legs[leg][0]]
        abad, hipj, knee = (to_trunk(data.xanchor[j]) for j in jids)
        gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, prefix + names.legs[leg][1])
        foot = to_trunk(data.geom_xpos[gid])
        thigh, shank = knee - hipj, foot - knee
        hip.append(abad)
        lateral.append(hipj[1] - abad[1])
        l1.append(np.hypot(thigh[0], thigh[2]))
        l2.append(np.hypot(shank[0], shank[2]))
        # Angle from straight down, positive backward (a +y rotation swings the foot to -x).
        b1.append(np.arctan2(-thigh[0], -thigh[2]))
        b2.append(np.arctan2(-shank[0], -shank[2]))
        radius.append(model.geom_size[gid][0])
    sign = np.array([cfg.knee_sign[leg] for leg in LEGS], dtype=float)
    arr = np.asarray
    return LegKinematics(arr(hip), arr(lateral), arr(l1), arr(l2), arr(b1), arr(b2), sign, arr(radius))
