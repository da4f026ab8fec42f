"""Load an existing (Menagerie-style) quadruped MJCF as a CART robot ``MjSpec``.

Torque motors are replaced by position servos with the config's gains, the free joint,
keyframes, lights and sensors of the file are dropped (the arena attaches the walker and
CART adds its own instrumentation), and only feet, trunk and fall geoms keep colliding.
"""

from __future__ import annotations

from pathlib import Path

import mujoco

from cart.config.schema import RobotConfig
from cart.errors import ConfigError
from cart.sim.instrumentation import ROBOT_CONTACT, instrument_robot
from cart.sim.package_files import resolve_file


def resolve_model_path(path: str) -> Path:
    return resolve_file(path, "robot.mjcf.path", "install the robots extra: pip install -e '.[robots]'")


def load_mjcf_robot(cfg: RobotConfig) -> mujoco.MjSpec:
    from cart.sim.robot_builder import robot_names  # one place defines the name map

    if cfg.mjcf is None:
        raise ConfigError("robot.mjcf: required when robot.source=mjcf")
    path = resolve_model_path(cfg.mjcf.path)
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except Exception as err:  # mujoco raises ValueError with the parser's message
        raise ConfigError(f"robot.mjcf.path: cannot parse {path}: {err}") from err
    spec.compiler.degree = False
    _absolute_asset_paths(spec, path.parent)
    for element in [*spec.actuators, *spec.sensors, *spec.keys, *spec.lights]:
        spec.delete(element)
    trunk = spec.body(cfg.mjcf.trunk_body)
    if trunk is not None:
        for joint in list(trunk.joints):
            if joint.type == mujoco.mjtJoint.mjJNT_FREE:
                spec.delete(joint)
        trunk.pos = [0.0, 0.0, 0.0]
    # The trunk's collision geoms and the named fall geoms touch the terrain (their contact
    # is a fall), and so do the feet (instrument_robot); other leg meshes become visual:
    # a calf mesh that grazes the ground mid-stride would otherwise push the robot around.
    names = robot_names(cfg)
    feet = {foot for _, foot in names.legs.values()}
    touching = set(names.fall_geoms) | feet
    for geom in spec.geoms:
        if not (geom.contype or geom.conaffinity):
            continue
        keep = geom.name in touching or geom.parent.name == cfg.mjcf.trunk_body
        geom.contype, geom.conaffinity = (ROBOT_CONTACT["contype"], ROBOT_CONTACT["conaffinity"]) if keep else (0, 0)
        geom.priority = 0  # terrain surfaces own the contact parameters
    instrument_robot(spec, cfg, names)
    return spec


def _absolute_asset_paths(spec: mujoco.MjSpec, model_dir: Path) -> None:
    """Make mesh and texture files absolute, so the spec survives an XML round trip."""
    mesh_dir = model_dir / (spec.meshdir or "")
    tex_dir = model_dir / (spec.texturedir or "")
    for mesh in spec.meshes:
        if mesh.file:
            mesh.file = str((mesh_dir / mesh.file).resolve())
    for tex in spec.textures:
        if tex.file:
            tex.file = str((tex_dir / tex.file).resolve())
    spec.meshdir = ""
    spec.texturedir = ""
