"""What every CART robot carries, whatever its source: servos, foot sensors, IMU, camera.

Both the primitive builder and the MJCF loader call :func:`instrument_robot`, so the
controller and the measurements find the same named elements on every robot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from cart.config.schema import LEGS, RobotConfig
from cart.errors import ConfigError

JOINT_SUFFIXES = ("abad", "hip", "knee")
# Robot geoms collide with the terrain only (terrain: contype 0, conaffinity 1), never
# with each other: cheaper collision and no leg-leg locking.
ROBOT_CONTACT = {"contype": 1, "conaffinity": 0}
TERRAIN_CONTACT = {"contype": 0, "conaffinity": 1}
CAMERA_NAME = "trunk_rgbd"
IMU_SITE = "cart_imu"  # prefixed: MJCF files often have their own "imu" site


@dataclass(frozen=True)
class RobotNames:
    trunk_body: str
    legs: dict[str, tuple[list[str], str]]  # leg -> ([abad, hip, knee] joints, foot geom)
    fall_geoms: list[str]


def foot_site(leg: str) -> str:
    return f"{leg}_foot_site"


def actuator_name(leg: str, i: int) -> str:
    return f"{leg}_{JOINT_SUFFIXES[i]}_servo"


def instrument_robot(spec: mujoco.MjSpec, cfg: RobotConfig, names: RobotNames) -> None:
    """Add position servos, foot sites and sensors, an IMU and the trunk RGB-D camera."""
    trunk = _find(spec.body(names.trunk_body), "robot.mjcf.trunk_body", names.trunk_body)
    for leg in LEGS:
        joints, foot = names.legs[leg]
        for i, jname in enumerate(joints):
            _find(spec.joint(jname), f"robot.mjcf.legs.{leg}.joints", jname)
            act = spec.add_actuator(name=actuator_name(leg, i), target=jname,
                                    trntype=mujoco.mjtTrn.mjTRN_JOINT)
            act.set_to_position(kp=cfg.kp, kv=cfg.kv)
            act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
            act.forcerange = [-cfg.torque_limit, cfg.torque_limit]
            # No ctrlrange: gravity feed-forward is folded into the position target and may
            # lie outside the joint range.
            act.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
        geom = _find(spec.geom(foot), f"robot.mjcf.legs.{leg}.foot_geom", foot)
        geom.contype, geom.conaffinity = ROBOT_CONTACT["contype"], ROBOT_CONTACT["conaffinity"]
        radius = geom.size[0]
        # The touch site is a little larger than the foot so it sees the foot's contacts.
        geom.parent.add_site(name=foot_site(leg), pos=list(geom.pos),
                             type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[radius * 1.3, 0, 0],
                             rgba=[0, 0, 0, 0])
        spec.add_sensor(name=f"{leg}_touch", type=mujoco.mjtSensor.mjSENS_TOUCH,
                        objtype=mujoco.mjtObj.mjOBJ_SITE, objname=foot_site(leg))
        spec.add_sensor(name=f"{leg}_foot_linvel", type=mujoco.mjtSensor.mjSENS_FRAMELINVEL,
                        objtype=mujoco.mjtObj.mjOBJ_SITE, objname=foot_site(leg))
        spec.add_sensor(name=f"{leg}_foot_angvel", type=mujoco.mjtSensor.mjSENS_FRAMEANGVEL,
                        objtype=mujoco.mjtObj.mjOBJ_SITE, objname=foot_site(leg))
    for gname in names.fall_geoms:
        g = _find(spec.geom(gname), "robot.mjcf.fall_geoms", gname)
        g.contype, g.conaffinity = ROBOT_CONTACT["contype"], ROBOT_CONTACT["conaffinity"]
    trunk.add_site(name=IMU_SITE, pos=[0, 0, 0], size=[0.01, 0, 0], rgba=[0, 0, 0, 0])
    spec.add_sensor(name=f"{IMU_SITE}_gyro", type=mujoco.mjtSensor.mjSENS_GYRO,
                    objtype=mujoco.mjtObj.mjOBJ_SITE, objname=IMU_SITE)
    spec.add_sensor(name=f"{IMU_SITE}_accel", type=mujoco.mjtSensor.mjSENS_ACCELEROMETER,
                    objtype=mujoco.mjtObj.mjOBJ_SITE, objname=IMU_SITE)
    pitch = math.radians(cfg.camera.pitch_deg)
    # MuJoCo cameras look along their -z; x points right (-y of the trunk), y up, tilted.
    trunk.add_camera(name=CAMERA_NAME, pos=list(cfg.camera.pos), fovy=cfg.camera.fovy_deg,
                     quat=_camera_quat(pitch))


def _camera_quat(pitch: float) -> list[float]:
    """Quaternion of a camera looking along +x, tilted ``pitch`` rad below the horizon."""
    s, c = math.sin(pitch), math.cos(pitch)
    # Rows of the rotation matrix whose columns are x_cam=(0,-1,0), y_cam=(s,0,c), z_cam=(-c,0,s).
    mat = np.array([0.0, s, -c, -1.0, 0.0, 0.0, 0.0, c, s])
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, mat)
    return quat.tolist()


def _find(element, key: str, name: str):
    if element is None:
        raise ConfigError(f"{key}: no element named {name!r} in the robot model")
    return element
