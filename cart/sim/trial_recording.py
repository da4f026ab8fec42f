"""Recording a trial (``record=mcap|rerun``): the simulator's state read into the log sinks
of ``cart.logs`` after every control tick and at every decision.

Recording only reads: it renders the trunk camera at decisions whose policy did not (the
episode shares one render per state), draws no random numbers and never writes to the
physics, so a recorded trial has the same result as an unrecorded one (tested).
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
from omegaconf import DictConfig, OmegaConf

from cart.config.schema import LEGS
from cart.errors import ConfigError
from cart.logs import ros2_messages as ros
from cart.logs.log_observations import scan_points_world
from cart.logs.trial_log import DecisionState, StaticInfo, TickState, TrialSink
from cart.sim.measurements import stance_slip_speed
from cart.sim.task import TraversalTask

SUFFIX = {"mcap": ".mcap", "rerun": ".rrd"}


def recording_path(kind: str, directory: Path, name: str) -> Path | None:
    """Where a trial named ``name`` is recorded under ``directory`` (None: not recorded)."""
    return None if kind == "none" else Path(directory) / "recordings" / f"{name}{SUFFIX[kind]}"


def recorder_from_config(cfg: DictConfig, path: Path, task: TraversalTask, physics,
                         candidates: np.ndarray) -> TrialRecorder:
    """A :class:`TrialRecorder` whose terrain is drawn in the config's visual-class colours."""
    return TrialRecorder(path, task, physics, candidates, OmegaConf.to_object(cfg.surfaces).visual_rgb())


def make_sink(path: Path) -> TrialSink:
    if path.suffix == ".mcap":
        from cart.logs.trial_log import McapTrialSink

        return McapTrialSink(path)
    if path.suffix == ".rrd":
        from cart.logs.rerun_log import RerunTrialSink

        return RerunTrialSink(path, name=path.stem)
    raise ConfigError(f"recording {path}: the suffix must be .mcap or .rrd")


def _ns(t: float) -> int:
    return int(round(t * 1e9))


class TrialRecorder:
    """Reads one traversal task's physics into a :class:`TrialSink`."""

    def __init__(self, path: Path, task: TraversalTask, physics, candidates: np.ndarray,
                 visual_rgb: dict[str, tuple] | None = None) -> None:
        self.task, self.physics = task, physics
        self.sink = make_sink(Path(path))
        m, d, lay = physics.model.ptr, physics.data.ptr, task.layout
        self.joint_names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, int(m.actuator_trnid[a, 0]))
                            for a in lay.actuators]
        base_r = d.xmat[lay.trunk_body].reshape(3, 3)
        base_p = d.xpos[lay.trunk_body]
        optical = d.cam_xmat[lay.camera].reshape(3, 3) @ np.diag([1.0, -1.0, -1.0])  # MuJoCo: -z forward, y up
        course = task.course
        info = StaticInfo(
            joint_names=self.joint_names, foot_names=list(LEGS),
            camera_translation=base_r.T @ (d.cam_xpos[lay.camera] - base_p), camera_rotation=base_r.T @ optical,
            image_size=(int(task.cfg.image_height), int(task.cfg.image_width)), fovy_deg=float(m.cam_fovy[lay.camera]),
            candidates=np.asarray(candidates, dtype=np.float64), terrain_heights=course.heights,
            terrain_origin=(course.x_origin, course.y_origin, course.resolution),
            tiles=[(t.x0, t.x1, t.visual, t.physical) for t in course.tiles], visual_rgb=dict(visual_rgb or {}),
            h0=float(task.command.body_height),
            start_position=tuple(float(v) for v in d.qpos[lay.free_qpos:lay.free_qpos + 3]))
        self.sink.start(info, _ns(d.time))

    def tick(self) -> None:
        d, lay, task = self.physics.data.ptr, self.task.layout, self.task
        r = d.xmat[lay.trunk_body].reshape(3, 3)
        q, f = lay.free_qpos, lay.free_dof
        cmd = task.command
        alpha, dh = task.alpha_dh
        self.sink.tick(TickState(
            t_ns=_ns(d.time), joint_position=d.qpos[lay.joint_qpos], joint_velocity=d.qvel[lay.joint_dof],
            joint_effort=d.actuator_force[lay.actuators], base_position=d.qpos[q:q + 3].copy(),
            base_orientation=ros.matrix_to_quat(r), base_linear=r.T @ d.qvel[f:f + 3],
            base_angular=d.qvel[f + 3:f + 6].copy(), acceleration=d.sensordata[lay.accel_adr:lay.accel_adr + 3].copy(),
            foot_contact=d.sensordata[lay.touch_adr] > 1.0, foot_force=d.sensordata[lay.touch_adr].copy(),
            foot_slip=stance_slip_speed(d, lay), foot_positions=d.site_xpos[lay.foot_sites].copy(),
            command=np.array([cmd.vx, cmd.vy, cmd.yaw_rate, cmd.body_height]), alpha=alpha, dh=dh))

    def decision(self, observation: dict, method: str, chosen: int, alpha: float, dh: float, blind: bool,
                 scores: np.ndarray | None = None, context: np.ndarray | None = None) -> None:
        d, lay = self.physics.data.ptr, self.task.layout
        q = lay.free_qpos
        position = d.qpos[q:q + 3].copy()
        xy = scan_points_world(position, d.xmat[lay.trunk_body].reshape(3, 3), self.task.scan_grid)
        points = np.column_stack([xy, self.task.course.height_at(xy[:, 0], xy[:, 1])])
        self.sink.decision(DecisionState(
            t_ns=_ns(d.time), rgb=np.ascontiguousarray(observation["rgb"].transpose(1, 2, 0)),
            depth=observation["depth"].astype(np.float32), scan_points=points, visual=str(observation["visual"]),
            physical=str(observation["physical"]), method=method, chosen=chosen, alpha=alpha, dh=dh, blind=blind,
            scores=scores, context=context))

    def cost(self, cost: float, terms: np.ndarray, fell: bool) -> None:
        names = ("slip", "tracking", "effort", "rate")[:len(terms)]  # "rate": with cost.w_rate > 0
        self.sink.cost(_ns(self.physics.data.ptr.time), cost, dict(zip(names, map(float, terms), strict=True)), fell)

    def close(self) -> Path:
        return self.sink.close()

