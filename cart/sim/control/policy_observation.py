"""The observation vector of a learned locomotion policy: pure functions of the physics state.

A policy's YAML lists blocks (``controller.observation``: term and scale) in input order;
each term below reads one quantity for a batch of N robots, joint terms in the policy's
joint order. The legged-gym / Isaac Lab conventions: angular velocity in the base frame,
gravity projected into the base frame (``[0, 0, -1]`` standing level), joint positions
relative to the policy's default pose.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from cart.config.schema import PolicyObservationTerm
from cart.errors import ConfigError
from cart.sim.measurements import trunk_motion_batch
from cart.sim.robot import RobotLayout


@dataclass(frozen=True)
class PolicyInputs:
    """What a policy may observe, for N robots; joint arrays (N, J) in the policy's order."""

    ang_vel: np.ndarray  # (N, 3) base angular velocity, base frame
    gravity: np.ndarray  # (N, 3) unit gravity, base frame
    command: np.ndarray  # (N, 3) vx, vy (yaw-aligned base frame), yaw rate
    joint_pos_rel: np.ndarray
    joint_vel: np.ndarray
    last_action: np.ndarray

    @classmethod
    def gather(cls, datas: Sequence[mujoco.MjData], layout: RobotLayout, policy_to_layout: np.ndarray,
               default_pose: np.ndarray, commands: np.ndarray, last_action: np.ndarray) -> PolicyInputs:
        f = layout.free_dof
        qpos, qvel = layout.joint_qpos[policy_to_layout], layout.joint_dof[policy_to_layout]
        rot, _ = trunk_motion_batch(datas, layout)
        return cls(
            ang_vel=np.stack([d.qvel[f + 3:f + 6] for d in datas]),  # a free joint's rotational dofs are body-frame
            gravity=-rot[:, 2, :],  # R^T (0, 0, -1)
            command=np.asarray(commands, dtype=float)[:, :3],
            joint_pos_rel=np.stack([d.qpos[qpos] for d in datas]) - default_pose,
            joint_vel=np.stack([d.qvel[qvel] for d in datas]),
            last_action=last_action,
        )


TERMS: dict[str, Callable[[PolicyInputs], np.ndarray]] = {
    "base_ang_vel": lambda i: i.ang_vel,
    "projected_gravity": lambda i: i.gravity,
    "command": lambda i: i.command,
    "joint_pos_rel": lambda i: i.joint_pos_rel,
    "joint_vel": lambda i: i.joint_vel,
    "last_action": lambda i: i.last_action,
}
_JOINT_TERMS = {"joint_pos_rel", "joint_vel", "last_action"}


def observation_width(terms: Sequence[PolicyObservationTerm], num_joints: int) -> int:
    """Length of the vector the blocks build; an unknown term is a one-line ConfigError."""
    width = 0
    for k, block in enumerate(terms):
        if block.term not in TERMS:
            raise ConfigError(f"controller.observation[{k}].term: {block.term!r}; allowed: {', '.join(TERMS)}")
        width += num_joints if block.term in _JOINT_TERMS else 3
    return width


def build_observation(terms: Sequence[PolicyObservationTerm], inputs: PolicyInputs, clip: float) -> np.ndarray:
    """(N, width) float32: the scaled blocks side by side, clipped to +-``clip``."""
    obs = np.concatenate([TERMS[block.term](inputs) * block.scale for block in terms], axis=1)
    return np.clip(obs, -clip, clip).astype(np.float32)
