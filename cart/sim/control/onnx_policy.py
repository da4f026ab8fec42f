"""A pretrained velocity-tracking policy behind the LowLevelController protocol.

The policy is an ONNX file run with onnxruntime on CPU; its joint order, default pose,
action scale, observation layout and PD gains come from its YAML (``conf/controller/``),
so another policy needs a YAML and its file, not code. One onnxruntime call per tick serves
the K branches of a labelling step (the batch dimension is made symbolic at load time).
Joints are matched by name, so a policy's FR, FL, RR, RL order and CART's FL, FR, HL, HR
layout never have to agree. The policy has no body-height input: it accepts vx, vy and
yaw rate only, and a TSS library with a dh axis is refused for it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from omegaconf import DictConfig, OmegaConf

from cart.config.schema import LEGS, OnnxPolicyConfig, RobotConfig
from cart.errors import ConfigError
from cart.sim.control.base import BaseCommand
from cart.sim.control.policy_observation import PolicyInputs, build_observation, observation_width
from cart.sim.package_files import resolve_file
from cart.sim.robot import RobotLayout
from cart.sim.robot_builder import robot_names

_INSTALL_RUNTIME = "pip install -e '.[policy]'"


def policy_config(params: dict[str, Any] | DictConfig) -> OnnxPolicyConfig:
    """The typed policy config from ``controller`` params (``_target_`` ignored)."""
    node = OmegaConf.merge(OmegaConf.structured(OnnxPolicyConfig), params)
    return OmegaConf.to_object(node)


def policy_to_layout(joint_names: list[str], robot: RobotConfig) -> np.ndarray:
    """For each policy joint, its index in CART's layout order (FL, FR, HL, HR x abad, hip, knee)."""
    names = robot_names(robot)
    layout_names = [j for leg in LEGS for j in names.legs[leg][0]]
    missing = [n for n in joint_names if n not in layout_names]
    if missing:
        raise ConfigError(f"controller.joint_names: robot {robot.name} has no joint {missing[0]!r} "
                          f"(its joints: {', '.join(layout_names)})")
    if len(set(joint_names)) != len(layout_names) or len(joint_names) != len(layout_names):
        raise ConfigError(f"controller.joint_names: must name each of the robot's {len(layout_names)} "
                          f"leg joints once; got {len(joint_names)}")
    return np.array([layout_names.index(n) for n in joint_names])


class PolicySession:
    """An onnxruntime session over a batch of observations: (N, width) -> actions (N, J)."""

    def __init__(self, path: Path, width: int, num_joints: int) -> None:
        try:
            import onnx
            import onnxruntime as ort
        except ImportError as err:
            raise ConfigError(f"controller=onnx_policy: {err.name} is not installed ({_INSTALL_RUNTIME})") from None
        try:
            model = onnx.load(str(path))
        except Exception as err:  # protobuf decode errors have no common base class
            raise ConfigError(f"controller.policy_path: {path} is not an ONNX model ({err})") from None
        inputs, outputs = model.graph.input, model.graph.output
        if len(inputs) != 1 or len(outputs) < 1:
            raise ConfigError(f"controller.policy_path: {path} must have one input and an action output; "
                              f"it has {len(inputs)} inputs")
        got_in, got_out = (_last_dim(v) for v in (inputs[0], outputs[0]))
        if got_in != width:
            raise ConfigError(f"controller.observation: the layout builds {width} values but {path.name} "
                              f"takes {got_in}")
        if got_out != num_joints:
            raise ConfigError(f"controller.joint_names: {num_joints} joints but {path.name} outputs {got_out} actions")
        for value in (inputs[0], outputs[0]):  # a batch of K branches in one call
            value.type.tensor_type.shape.dim[0].dim_param = "batch"
        options = ort.SessionOptions()
        # Parallelism comes from worker processes; one thread each avoids oversubscription.
        options.intra_op_num_threads = options.inter_op_num_threads = 1
        self._session = ort.InferenceSession(model.SerializeToString(), options,
                                             providers=["CPUExecutionProvider"])
        self._input = inputs[0].name
        self._output = outputs[0].name

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return self._session.run([self._output], {self._input: obs})[0].astype(np.float64)


def _last_dim(value) -> int:
    dims = value.type.tensor_type.shape.dim
    return int(dims[-1].dim_value) if len(dims) == 2 else -1


def load_policy(cfg: OnnxPolicyConfig, robot: RobotConfig) -> tuple[PolicySession, np.ndarray]:
    """Check the YAML against the robot and the file (one-line errors) and open the session."""
    order = policy_to_layout(list(cfg.joint_names), robot)
    n = len(order)
    for key in ("default_pose", "action_scale"):
        if len(getattr(cfg, key)) != n:
            raise ConfigError(f"controller.{key}: {len(getattr(cfg, key))} values for {n} joints")
    width = observation_width(cfg.observation, n)
    path = resolve_file(cfg.policy_path, "controller.policy_path", cfg.install_hint or "see README")
    return PolicySession(path, width, n), order


@dataclass
class PolicyState:
    """What the policy remembers between ticks (its last action), for N robots."""

    last_action: np.ndarray  # (N, J)

    def copy(self) -> PolicyState:
        return PolicyState(self.last_action.copy())

    def repeat(self, n: int) -> PolicyState:
        return PolicyState(np.repeat(self.last_action, n, axis=0))


class OnnxPolicyController:
    """A pretrained policy at its own rate, PD gains and default pose."""

    channels = ("vx", "vy", "yaw_rate")  # no body-height input

    def __init__(self, robot: RobotConfig, layout: RobotLayout, control_dt: float = 0.02,
                 **params: Any) -> None:
        self.cfg = policy_config(params)
        check_rate(self.cfg, control_dt)
        self.control_dt = control_dt
        self.layout = layout
        self._session, self._to_layout = load_policy(self.cfg, robot)
        self._default = np.asarray(self.cfg.default_pose, dtype=float)
        self._scale = np.asarray(self.cfg.action_scale, dtype=float)
        self._actuators = layout.actuators[self._to_layout]  # policy order
        self.state = PolicyState(np.zeros((1, len(self._default))))

    @classmethod
    def check_config(cls, params: dict[str, Any], robot: RobotConfig, control_dt: float) -> None:
        """Everything the constructor would refuse, before any world is built."""
        cfg = policy_config(params)
        check_rate(cfg, control_dt)
        load_policy(cfg, robot)

    # -- protocol ---------------------------------------------------------------------
    def standing_pose(self, height: float) -> np.ndarray:
        """The policy's default pose in layout order (its height is ``controller.stand_height``)."""
        pose = np.zeros(len(self._default))
        pose[self._to_layout] = self._default
        return pose

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        self.state = PolicyState(np.zeros((1, len(self._default))))

    def get_state(self) -> PolicyState:
        return self.state.copy()

    def set_state(self, state: PolicyState) -> None:
        self.state = state.copy()

    def compute(self, data: mujoco.MjData, command: BaseCommand) -> np.ndarray:
        self.compute_batch(self.state, [data], command.as_row())
        return data.ctrl[self.layout.actuators].copy()

    def compute_batch(self, state: PolicyState, datas: list[mujoco.MjData], commands: np.ndarray) -> None:
        """One onnxruntime call for the batch; ``state`` advances, each data gets its targets."""
        inputs = PolicyInputs.gather(datas, self.layout, self._to_layout, self._default, commands,
                                     state.last_action)
        obs = build_observation(self.cfg.observation, inputs, self.cfg.clip_observation)
        action = np.clip(self._session(obs), -self.cfg.clip_action, self.cfg.clip_action)
        state.last_action[:] = action
        targets = self._default + action * self._scale
        for d, t in zip(datas, targets, strict=True):
            d.ctrl[self._actuators] = t


def check_rate(cfg: OnnxPolicyConfig, control_dt: float) -> None:
    if abs(control_dt - cfg.policy_dt) > 1e-9:
        raise ConfigError(f"physics: timestep x control_substeps = {control_dt:g} s, but controller.policy_dt is "
                          f"{cfg.policy_dt:g} s: a policy runs at the rate it was trained at")
