"""Quadruped ``MjSpec`` from a :class:`RobotConfig` of kinematic and inertial parameters.

The spec holds the trunk (no free joint: the arena attaches the walker with one), four
3-DoF legs with position servos, sphere feet, and the instrumentation every CART robot
carries (see :mod:`cart.sim.instrumentation`).
"""

from __future__ import annotations

import mujoco

from cart.config.schema import LEGS, RobotConfig
from cart.sim.instrumentation import JOINT_SUFFIXES, ROBOT_CONTACT, RobotNames, instrument_robot

_SIDE = {"FL": (1, 1), "FR": (1, -1), "HL": (-1, 1), "HR": (-1, -1)}  # (front?, left?) signs


def builtin_names(leg: str) -> tuple[list[str], str]:
    """Joint names (abad, hip, knee) and foot geom name of a built-in robot's leg."""
    return [f"{leg}_{s}" for s in JOINT_SUFFIXES], f"{leg}_foot"


def robot_names(cfg: RobotConfig) -> RobotNames:
    """The names that locate trunk, joints, feet and fall geoms, for either source."""
    if cfg.source == "mjcf":
        src = cfg.mjcf
        legs = {leg: (list(src.legs[leg].joints), src.legs[leg].foot_geom) for leg in LEGS}
        return RobotNames(src.trunk_body, legs, list(src.fall_geoms))
    legs = {leg: builtin_names(leg) for leg in LEGS}
    return RobotNames("trunk", legs, ["trunk_geom"] + [f"{leg}_shank_geom" for leg in LEGS])


def build_robot_spec(cfg: RobotConfig) -> mujoco.MjSpec:
    """A quadruped from primitives: box trunk, capsule links, sphere feet.

    Masses sit on the geoms (MuJoCo derives the inertias), which keeps the spec's XML
    round trip exact.
    """
    spec = mujoco.MjSpec()
    spec.modelname = cfg.name
    spec.compiler.degree = False  # joint ranges below are radians
    trunk = spec.worldbody.add_body(name="trunk")
    trunk.add_geom(name="trunk_geom", type=mujoco.mjtGeom.mjGEOM_BOX, size=[s / 2 for s in cfg.trunk_size],
                   mass=cfg.trunk_mass, rgba=[0.85, 0.55, 0.15, 1.0], **ROBOT_CONTACT)
    hx, hy = cfg.hip_offset
    r = cfg.link_radius
    joint_kw = {"armature": cfg.armature, "damping": cfg.joint_damping}
    visual_only = {"contype": 0, "conaffinity": 0}
    for leg in LEGS:
        fx, sy = _SIDE[leg]
        joints, foot_name = builtin_names(leg)
        hip = trunk.add_body(name=f"{leg}_hip", pos=[fx * hx, sy * hy, 0.0])
        hip.add_joint(name=joints[0], axis=[1, 0, 0], range=cfg.abad_range, **joint_kw)
        hip.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[r * 1.3, 0, 0], mass=cfg.hip_mass,
                     rgba=[0.2, 0.2, 0.2, 1], **visual_only)
        thigh = hip.add_body(name=f"{leg}_thigh", pos=[0.0, sy * cfg.abad_offset, 0.0])
        thigh.add_joint(name=joints[1], axis=[0, 1, 0], range=cfg.hip_range, **joint_kw)
        thigh.add_geom(type=mujoco.mjtGeom.mjGEOM_CAPSULE, fromto=[0, 0, 0, 0, 0, -cfg.thigh_length],
                       size=[r, 0, 0], mass=cfg.thigh_mass, rgba=[0.3, 0.3, 0.3, 1], **visual_only)
        shank = thigh.add_body(name=f"{leg}_shank", pos=[0, 0, -cfg.thigh_length])
        shank.add_joint(name=joints[2], axis=[0, 1, 0], range=_knee_range(cfg, leg), **joint_kw)
        # The shank's capsule stops short of the foot so only the foot touches in normal
        # walking; its contact with the ground (a knee on the floor) is a fall.
        shank.add_geom(name=f"{leg}_shank_geom", type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                       fromto=[0, 0, 0, 0, 0, -cfg.shank_length * 0.75], size=[r * 0.7, 0, 0],
                       mass=cfg.shank_mass, rgba=[0.35, 0.35, 0.35, 1], **ROBOT_CONTACT)
        shank.add_geom(name=foot_name, type=mujoco.mjtGeom.mjGEOM_SPHERE, pos=[0, 0, -cfg.shank_length],
                       size=[cfg.foot_radius, 0, 0], rgba=[0.1, 0.1, 0.1, 1], mass=0.05,
                       friction=[cfg.foot_friction, 0.005, 0.0001], condim=3, **ROBOT_CONTACT)
    instrument_robot(spec, cfg, robot_names(cfg))
    return spec


def _knee_range(cfg: RobotConfig, leg: str) -> list[float]:
    """Restrict the knee to its configured bending direction, keeping a straight-leg margin."""
    lo, hi = cfg.knee_range
    if cfg.knee_sign[leg] < 0:
        return [lo, min(hi, -0.05)]
    return [max(lo, 0.05), hi]
