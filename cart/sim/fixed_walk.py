"""One walk with a fixed high-level command (alpha, dh) through the composer traversal task:
its episode metrics (and, optionally, a follow-camera video)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
from dm_control import composer
from hydra.utils import get_class
from omegaconf import DictConfig

from cart.config.schema import TssConfig
from cart.config.validate import check_range, validate_world
from cart.errors import ConfigError
from cart.logs import check_record
from cart.sim.metrics import episode_metrics
from cart.sim.setup import controller_factory, task_config, world_from_config
from cart.sim.task import TraversalTask
from cart.sim.video import FollowVideo


def validate_walk(cfg: DictConfig) -> None:
    validate_world(cfg)
    check_record(str(cfg.record))
    check_range(cfg, "duration", 0.0, 3600.0, strict_lo=True)
    check_range(cfg, "speed", 0.0, 3.0)
    check_range(cfg, "alpha", 0.0, 2.0)
    check_range(cfg, "dh", -0.2, 0.2)
    channels = getattr(get_class(str(cfg.controller._target_)), "channels", ())
    if cfg.dh != 0 and "body_height" not in channels:
        raise ConfigError(f"dh={cfg.dh}: controller {cfg.controller._target_} has no body-height channel "
                          f"(its channels: {', '.join(channels)}); use dh=0")


def walk(cfg: DictConfig, out_dir: Path | None = None, foot_offset_y: float = 0.0, name: str = "walk") -> dict:
    """Metrics of one fixed-command walk; ``foot_offset_y`` injects the lateral stance-foot
    offset dq (m) into the controller's foot targets (the dq-vibration study). With
    ``record`` set, recorded to ``out_dir/recordings/<name>``."""
    validate_walk(cfg)
    world = world_from_config(cfg)
    task_cfg = dataclasses.replace(task_config(cfg), speed=float(cfg.speed))
    task = TraversalTask(world, controller_factory(cfg, world.robot), task_cfg,
                         control_substeps=cfg.physics.control_substeps)
    env = composer.Environment(task, time_limit=float(cfg.duration), random_state=np.random.RandomState(cfg.seed),
                               strip_singleton_obs_buffer_dim=True)
    step = env.reset()
    if hasattr(task.controller, "foot_offset_y"):
        task.controller.foot_offset_y = float(foot_offset_y)
    elif foot_offset_y:
        raise ConfigError(f"controller._target_={cfg.controller._target_}: cannot inject a stance-foot offset "
                          "(the dq-vibration study needs controller=trot)")
    video = FollowVideo(env.physics.model.ptr, task.layout, distance=float(cfg.video_distance),
                        course=world.course) if cfg.video else None
    recorder = _recorder(cfg, out_dir, task, env.physics, name)
    ticks = int(round(TssConfig().decision_dt / task.control_timestep))  # CART's decision period
    action = np.array([cfg.alpha, cfg.dh])
    tick = 0
    while not step.last():
        if recorder is not None and tick % ticks == 0 and tick > 0:  # what CART would see at its decisions
            recorder.decision(task.observation(env.physics), "fixed", -1, float(cfg.alpha), float(cfg.dh), False)
        step = env.step(action)
        tick += 1
        if recorder is not None:
            recorder.tick()
        if video is not None:
            video.maybe_capture(env.physics.data.ptr, f"fixed command: alpha {cfg.alpha:.2f}  dh {cfg.dh:+.3f} m")
    task.close()
    metrics = episode_metrics(task.log.as_arrays(), task.control_timestep, task.success, task.fell)
    if video is not None and out_dir is not None:
        metrics["video"] = str(video.save(out_dir / "walk.mp4"))
    if recorder is not None:
        metrics["recording"] = str(recorder.close())
    return metrics


def _recorder(cfg: DictConfig, out_dir: Path | None, task: TraversalTask, physics, name: str):
    if str(cfg.record) == "none" or out_dir is None:
        return None
    from cart.sim.trial_recording import recorder_from_config, recording_path

    return recorder_from_config(cfg, recording_path(str(cfg.record), out_dir, name), task, physics,
                                np.array([[cfg.alpha, cfg.dh]]))
