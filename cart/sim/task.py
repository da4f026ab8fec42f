"""Point-to-point traversal of a terrain course, as a dm-control composer Task.

The action is CART's high-level command ``(alpha, dh)``: the task turns it into a base
command ``v_cmd = alpha * v_ref``, ``h_cmd = h0 + dh`` around a reference velocity toward
the goal (with heading and cross-track correction) and runs the low-level controller at
the control rate. The episode ends on a fall, at the goal, or at the time limit.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from dm_control import composer
from dm_control.composer.observation import observable
from dm_env import specs

from cart.config.schema import TaskConfig
from cart.sim import measurements as meas
from cart.sim import observations as obs
from cart.sim.control.base import BaseCommand, LowLevelController
from cart.sim.rendering import RgbdCamera
from cart.sim.robot import RobotLayout
from cart.sim.world import World, place_robot

ControllerFactory = Callable[[RobotLayout], LowLevelController]


@dataclass
class EpisodeLog:
    """Per-control-tick records of one episode; arrays via :meth:`as_arrays`."""

    rows: dict[str, list] = field(default_factory=lambda: {k: [] for k in (
        "t", "x", "rpy", "angvel", "slip", "stance", "v_cmd", "v_base", "effort", "alpha", "dh")})

    def append(self, **values) -> None:
        for k, v in values.items():
            self.rows[k].append(v)

    def as_arrays(self) -> dict[str, np.ndarray]:
        return {k: np.asarray(v) for k, v in self.rows.items()}


class TraversalTask(composer.Task):
    def __init__(self, world: World, controller_factory: ControllerFactory, cfg: TaskConfig,
                 control_substeps: int = 10) -> None:
        self._world = world
        self.cfg = cfg
        self._factory = controller_factory
        physics_dt = world.arena.mjcf_model.option.timestep or 0.002
        self.set_timesteps(control_timestep=physics_dt * control_substeps, physics_timestep=physics_dt)
        self.layout: RobotLayout | None = None
        self.controller: LowLevelController | None = None
        self.command = BaseCommand(body_height=world.robot.h0)
        self.v_ref = np.zeros(2)
        self._alpha_dh = (1.0, 0.0)
        self.log = EpisodeLog()
        self.fell = False
        self.success = False
        self._camera: RgbdCamera | None = None
        self._scan_grid = obs.scan_grid(cfg.scan_rows, cfg.scan_cols, cfg.scan_length, cfg.scan_width,
                                        cfg.scan_behind)
        self._window = np.zeros((cfg.proprio_window, obs.PROPRIO_DIM), dtype=np.float32)
        self._task_observables = self._make_observables()
        world.walker.observables.enable_all()

    # -- composer interface -----------------------------------------------------------
    @property
    def root_entity(self) -> composer.Entity:
        return self._world.arena

    @property
    def task_observables(self) -> dict:
        return self._task_observables

    @property
    def course(self):
        return self._world.course

    def after_compile(self, physics, random_state) -> None:
        self.layout = self._world.layout(physics.model.ptr)
        self.controller = self._factory(self.layout)
        if hasattr(self.controller, "set_height_map"):  # a controller that plans from the ground ahead
            self.controller.set_height_map(self.course.height_at)
        self._camera = None  # a new model needs new renderers

    def action_spec(self, physics) -> specs.BoundedArray:
        return specs.BoundedArray((2,), np.float64, minimum=[0.0, -0.2], maximum=[2.0, 0.2], name="alpha_dh")

    def initialize_episode(self, physics, random_state) -> None:
        m, d = physics.model.ptr, physics.data.ptr
        h0 = self._world.robot.h0
        place_robot(m, d, self.layout, self.course, self.controller.standing_pose(h0), h0 + 0.01)
        self.controller.reset(m, d)
        self.command = BaseCommand(body_height=h0)
        self.v_ref = np.zeros(2)
        self.log = EpisodeLog()
        self.fell = self.success = False
        self._window[:] = 0.0

    def before_step(self, physics, action, random_state) -> None:
        alpha, dh = float(action[0]), float(action[1])
        d, cfg = physics.data.ptr, self.cfg
        self.command, v_ref = obs.high_level_command(d, self.layout, cfg.speed, cfg.heading_gain,
                                                     cfg.lateral_gain, self._world.robot.h0, alpha, dh)
        self.v_ref = np.array(v_ref)  # the tick's reference velocity (xy), for its rollout cost
        self.controller.compute(d, self.command)
        self._alpha_dh = (alpha, dh)

    def after_step(self, physics, random_state) -> None:
        d, lay = physics.data.ptr, self.layout
        q = lay.free_qpos
        x, y = d.qpos[q], d.qpos[q + 1]
        cmd = np.array([self.command.vx, self.command.vy, self.command.yaw_rate, self.command.body_height])
        self._window = np.roll(self._window, -1, axis=0)
        self._window[-1] = obs.proprio_row(d, lay, cmd)
        self.log.append(
            t=d.time, x=x, rpy=meas.base_rpy(d, lay), angvel=meas.base_angular_velocity(d, lay),
            slip=meas.stance_slip_speed(d, lay), stance=meas.stance_mask(d, lay),
            v_cmd=cmd[:2], v_base=meas.base_velocity_yaw_frame(d, lay), effort=meas.torque_effort(d, lay),
            alpha=self._alpha_dh[0], dh=self._alpha_dh[1],
        )
        ground = self.course.ground_at_point(x, y)
        self.fell = meas.fell(d, lay, ground, self.cfg.fall_height_fraction * self._world.robot.h0,
                              math.cos(math.radians(self.cfg.fall_tilt_deg)))
        self.success = (not self.fell) and x >= self.course.goal_x - self.cfg.goal_margin

    def should_terminate_episode(self, physics) -> bool:
        return self.fell or self.success

    def get_reward(self, physics) -> float:
        return float(physics.data.ptr.qvel[self.layout.free_dof])  # forward progress

    def get_discount(self, physics) -> float:
        return 0.0 if self.fell else 1.0

    # -- helpers ----------------------------------------------------------------------
    def camera(self, physics) -> RgbdCamera:
        """The trunk RGB-D camera, created on first use (rendering only when asked)."""
        if self._camera is None:
            robot = self._world.robot
            self._camera = RgbdCamera(physics.model.ptr, self.layout.camera, self.cfg.image_height,
                                      self.cfg.image_width, robot.camera.depth_max)
        return self._camera

    def close(self) -> None:
        """Release the camera's GL contexts."""
        if self._camera is not None:
            self._camera.close()
            self._camera = None

    def rgbd(self, physics) -> np.ndarray:
        """S_v: (4, H, W) float32: RGB scaled to [0, 1] and depth in metres."""
        rgb, depth = self.camera(physics).render(physics.data.ptr)
        return np.concatenate([rgb.astype(np.float32) / 255.0, depth[None]], axis=0)

    def height_scan(self, physics) -> np.ndarray:
        """S_m: the 128-d height scan."""
        return obs.height_scan(physics.data.ptr, self.layout, self.course, self._scan_grid)

    def proprio_window(self) -> np.ndarray:
        """S_p: the last ``proprio_window`` control ticks of proprioception."""
        return self._window.copy()

    def observation(self, physics) -> dict:
        """What CART sees at a decision: RGB (3, H, W) uint8, depth (H, W) float16 metres,
        S_m, S_p, and the (visual, physical) class underfoot."""
        rgb, depth = self.camera(physics).render(physics.data.ptr)
        visual, physical = self.surfaces(physics)
        return {"rgb": rgb, "depth": depth.astype(np.float16), "height_scan": self.height_scan(physics),
                "proprio": self.proprio_window(), "visual": visual, "physical": physical}

    @property
    def alpha_dh(self) -> tuple[float, float]:
        """The high-level command (alpha, dh) of the last tick."""
        return self._alpha_dh

    @property
    def scan_grid(self) -> np.ndarray:
        """The height scan's points (N, 2) in the yaw frame."""
        return self._scan_grid

    def surfaces(self, physics) -> tuple[str, str]:
        """(visual class, physical class) under the robot."""
        q = self.layout.free_qpos
        return self.course.surface_at(*physics.data.ptr.qpos[q:q + 2])

    def _make_observables(self) -> dict:
        items = {
            "rgbd": observable.Generic(self.rgbd),
            "height_scan": observable.Generic(self.height_scan),
            "proprio_window": observable.Generic(lambda physics: self.proprio_window()),
            "stance_feet": observable.Generic(lambda physics: meas.stance_mask(physics.data.ptr, self.layout)),
            "foot_slip": observable.Generic(lambda physics: meas.stance_slip_speed(physics.data.ptr, self.layout)),
            "surface_visual": observable.Generic(lambda physics: np.array(self.surfaces(physics)[0])),
            "surface_physical": observable.Generic(lambda physics: np.array(self.surfaces(physics)[1])),
        }
        for name, item in items.items():
            item.enabled = name != "rgbd"  # the camera renders only when asked
        return items
