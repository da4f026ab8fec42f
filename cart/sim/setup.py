"""From a composed Hydra config to a world, a traversal task and its controller."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

from hydra.utils import get_class
from omegaconf import DictConfig, OmegaConf

from cart.config.schema import PhysicsConfig, RobotConfig, SurfaceLibrary, TaskConfig, TerrainConfig
from cart.errors import ConfigError
from cart.sim.control.base import COMMAND_CHANNELS, LowLevelController, check_library_channels
from cart.sim.robot import RobotLayout
from cart.sim.world import World, build_world
from cart.tss import build_library


def _obj(node: DictConfig):
    return OmegaConf.to_object(node)


def robot_for_controller(cfg: DictConfig) -> RobotConfig:
    """``cfg.robot`` as the controller needs it: a controller config with ``actuator`` (a learned
    policy's PD) sets the servo gains, one with ``stand_height`` the nominal base height."""
    robot: RobotConfig = _obj(cfg.robot)
    ctl = cfg.controller
    if ctl.get("actuator") is not None:
        robot = replace(robot, kp=float(ctl.actuator.kp), kv=float(ctl.actuator.kd),
                        torque_limit=float(ctl.actuator.torque_limit))
    if ctl.get("stand_height") is not None:
        robot = replace(robot, h0=float(ctl.stand_height))
    return robot


def world_from_config(cfg: DictConfig, seed: int | None = None, difficulty: float | None = None) -> World:
    task: TaskConfig = _obj(cfg.task)
    robot = robot_for_controller(cfg)
    terrain: TerrainConfig = _obj(cfg.terrain)
    surfaces: SurfaceLibrary = _obj(cfg.surfaces)
    physics: PhysicsConfig = _obj(cfg.physics)
    difficulty = float(cfg.difficulty if difficulty is None else difficulty)
    return build_world(robot, terrain, surfaces, difficulty, int(cfg.seed if seed is None else seed),
                       physics, image_size=(task.image_height, task.image_width))


def _controller_spec(cfg: DictConfig) -> tuple[type, dict, float]:
    """The class ``controller._target_`` names, its other params, and the control period."""
    params = OmegaConf.to_container(cfg.controller, resolve=True)
    return get_class(params.pop("_target_")), params, cfg.physics.timestep * cfg.physics.control_substeps


def controller_factory(cfg: DictConfig, robot: RobotConfig) -> Callable[[RobotLayout], LowLevelController]:
    """A function layout -> controller (the class named by ``controller._target_``), so a
    task can build its controller once its model is compiled."""
    cls, params, control_dt = _controller_spec(cfg)

    def make(layout: RobotLayout) -> LowLevelController:
        return cls(robot, layout, control_dt, **params)

    return make


def check_controller_accepts(cfg: DictConfig) -> None:
    """Refuse (one line) a TSS library (``cfg.tss``) that commands a channel ``cfg.controller``
    does not accept, and a controller class that does not declare its channels."""
    target = str(cfg.controller._target_)
    cls, params, control_dt = _controller_spec(cfg)
    channels = getattr(cls, "channels", None)
    if not channels or not set(channels) <= set(COMMAND_CHANNELS):
        raise ConfigError(f"controller._target_={target}: must declare `channels`, a subset of "
                          f"{', '.join(COMMAND_CHANNELS)}")
    if hasattr(cls, "check_config"):  # e.g. a policy file against its YAML and the robot
        cls.check_config(params, robot_for_controller(cfg), control_dt)
    sequences = build_library(OmegaConf.to_object(cfg.tss)).sequences
    check_library_channels(sequences, tuple(channels), target.rsplit(".", 1)[-1])


def task_config(cfg: DictConfig) -> TaskConfig:
    return _obj(cfg.task)
