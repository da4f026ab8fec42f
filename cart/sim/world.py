"""The simulated world as dm-control composer entities: a course arena and a quadruped walker.

Robot and course are built as ``MjSpec`` (the builders' native form) and handed to PyMJCF
through their XML, so composer owns attachment and compilation while the hot paths
(controller ticks, branch rollouts) run on the raw ``mujoco.MjModel``/``MjData``.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from dm_control import composer, mjcf
from dm_control.composer.observation import observable

from cart.config.schema import LEGS, PhysicsConfig, RobotConfig, SurfaceLibrary, TerrainConfig
from cart.errors import ConfigError
from cart.sim.instrumentation import IMU_SITE, actuator_name
from cart.sim.robot import RobotLayout, make_robot_spec, resolve_layout
from cart.sim.robot_builder import robot_names
from cart.sim.terrain.course import TerrainCourse, add_course_to_spec, build_course

_INTEGRATORS = {"euler": mujoco.mjtIntegrator.mjINT_EULER, "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
                "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT, "rk4": mujoco.mjtIntegrator.mjINT_RK4}


def _to_mjcf(spec: mujoco.MjSpec) -> mjcf.RootElement:
    return mjcf.from_xml_string(spec.to_xml())


class CourseArena(composer.Arena):
    """Owns the terrain: one heightfield geom per tile, plus lights, sky and global options."""

    def _build(self, course: TerrainCourse, surfaces: SurfaceLibrary, physics: PhysicsConfig,
               image_size: tuple[int, int] = (480, 640)) -> None:
        if physics.integrator not in _INTEGRATORS:
            raise ConfigError(f"physics.integrator: {physics.integrator!r}; allowed: {sorted(_INTEGRATORS)}")
        self.course = course
        spec = mujoco.MjSpec()
        spec.modelname = "course"
        spec.option.timestep = physics.timestep
        spec.option.integrator = _INTEGRATORS[physics.integrator]
        spec.visual.global_.offheight = max(image_size[0], 480)
        spec.visual.global_.offwidth = max(image_size[1], 640)
        spec.visual.quality.shadowsize = 0  # software rendering is ~3x slower with shadows
        spec.visual.headlight.ambient = [0.4, 0.4, 0.4]
        spec.visual.headlight.diffuse = [0.5, 0.5, 0.5]
        spec.add_texture(name="sky", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
                         builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT, rgb1=[0.55, 0.7, 0.9],
                         rgb2=[0.9, 0.93, 0.97], width=64, height=64)
        spec.worldbody.add_light(name="sun", pos=[course.length / 2, 0, 10], dir=[0.2, 0.1, -1],
                                 type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL, diffuse=[0.6, 0.6, 0.6],
                                 castshadow=False)
        add_course_to_spec(spec, course, surfaces)
        self._mjcf_root = _to_mjcf(spec)


class QuadrupedWalker(composer.Entity):
    """The robot entity; its name prefixes every element in the composed model.

    It owns the observables that need only the robot itself (joint state, IMU, foot
    touch); the task adds terrain-relative ones and S_v from the trunk camera.
    """

    def _build(self, cfg: RobotConfig) -> None:
        self.cfg = cfg
        self._mjcf_root = _to_mjcf(make_robot_spec(cfg))
        self._mjcf_root.model = cfg.name
        names = robot_names(cfg)
        self.leg_joints = [self._mjcf_root.find("joint", j) for leg in LEGS for j in names.legs[leg][0]]
        self.actuators = [self._mjcf_root.find("actuator", actuator_name(leg, i)) for leg in LEGS for i in range(3)]
        self.touch_sensors = [self._mjcf_root.find("sensor", f"{leg}_touch") for leg in LEGS]
        self.gyro = self._mjcf_root.find("sensor", f"{IMU_SITE}_gyro")
        self.accelerometer = self._mjcf_root.find("sensor", f"{IMU_SITE}_accel")

    def _build_observables(self) -> QuadrupedObservables:
        return QuadrupedObservables(self)

    @property
    def mjcf_model(self) -> mjcf.RootElement:
        return self._mjcf_root

    @property
    def prefix(self) -> str:
        return f"{self._mjcf_root.model}/"


class QuadrupedObservables(composer.Observables):
    """Proprioceptive and camera observables of a :class:`QuadrupedWalker`."""

    @composer.observable
    def joint_positions(self):
        return observable.MJCFFeature("qpos", self._entity.leg_joints)

    @composer.observable
    def joint_velocities(self):
        return observable.MJCFFeature("qvel", self._entity.leg_joints)

    @composer.observable
    def joint_torques(self):
        return observable.MJCFFeature("force", self._entity.actuators)

    @composer.observable
    def gyro(self):
        return observable.MJCFFeature("sensordata", self._entity.gyro)

    @composer.observable
    def accelerometer(self):
        return observable.MJCFFeature("sensordata", self._entity.accelerometer)

    @composer.observable
    def foot_touch(self):
        return observable.MJCFFeature("sensordata", self._entity.touch_sensors)


@dataclass
class World:
    """An arena with the walker attached, plus what was generated to build it."""

    arena: CourseArena
    walker: QuadrupedWalker
    course: TerrainCourse
    robot: RobotConfig

    def compile(self) -> tuple[mjcf.Physics, RobotLayout]:
        """Compile the composed model once, for use outside a composer environment."""
        physics = mjcf.Physics.from_mjcf_model(self.arena.mjcf_model)
        return physics, self.layout(physics.model.ptr)

    def layout(self, model: mujoco.MjModel) -> RobotLayout:
        return resolve_layout(model, self.robot, self.walker.prefix)


def build_world(robot: RobotConfig, terrain: TerrainConfig, surfaces: SurfaceLibrary, difficulty: float,
                seed: int, physics: PhysicsConfig | None = None,
                image_size: tuple[int, int] = (480, 640)) -> World:
    course = build_course(terrain, difficulty, seed, surfaces)
    arena = CourseArena(course, surfaces, physics or PhysicsConfig(), image_size)
    walker = QuadrupedWalker(robot)
    arena.add_free_entity(walker)
    return World(arena, walker, course, robot)


def place_robot(model: mujoco.MjModel, data: mujoco.MjData, layout: RobotLayout, course: TerrainCourse,
                joint_angles: np.ndarray, height: float, x: float | None = None) -> None:
    """Put the base level at ``height`` above the ground at the start, legs at ``joint_angles``."""
    mujoco.mj_resetData(model, data)
    x0 = course.start_x if x is None else x
    q = layout.free_qpos
    data.qpos[q:q + 3] = [x0, 0.0, float(course.height_at(x0, 0.0)) + height]
    data.qpos[q + 3:q + 7] = [1.0, 0.0, 0.0, 0.0]
    data.qpos[layout.joint_qpos] = joint_angles
    data.ctrl[layout.actuators] = joint_angles
    mujoco.mj_forward(model, data)
