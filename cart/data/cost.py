"""The rollout cost J of a candidate sequence (paper eqs. 3-6), normalised per robot.

Per control tick (50 Hz):
    l_dq     = sum over stance feet of the contact point's tangential speed / v_char
    l_track  = ||v_target_xy - v_base_xy|| / v_char
    l_effort = ||tau||^2 / (12 tau_char^2)
with v_char = sqrt(g L) (the Froude speed of leg length L) and tau_char = (m g / 4) L / 2
(a quarter of the weight on a half-leg lever), so the three terms are of order one for
any robot and the weights compare. Each term is averaged over the candidate's horizon;
J = w . terms, plus ``fall_penalty`` if the candidate fell (its rollout stops there).
``v_target`` is v_ref ("reference", default) or alpha * v_ref ("commanded", the paper's
literal text); conf/cost/default.yaml says why the default was measured to be "reference".
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cart.config.schema import CostConfig
from cart.errors import ConfigError
from cart.sim import measurements as meas
from cart.sim.robot import RobotLayout

TERMS = ("dq", "track", "effort")
TRACKING = ("reference", "commanded")


def validate_cost(cfg: CostConfig) -> None:
    weights = {"cost.w_dq": cfg.w_dq, "cost.w_track": cfg.w_track, "cost.w_effort": cfg.w_effort}
    negative = [k for k, w in weights.items() if w < 0]
    if negative:
        raise ConfigError(f"{negative[0]}={weights[negative[0]]}: cost weights must be >= 0")
    if not any(weights.values()):
        raise ConfigError("cost.w_dq, cost.w_track, cost.w_effort: all zero; at least one weight must be > 0")
    if cfg.tracking not in TRACKING:
        raise ConfigError(f"cost.tracking={cfg.tracking!r}: allowed: {', '.join(TRACKING)}")
    if cfg.fall_penalty < 0:
        raise ConfigError(f"cost.fall_penalty={cfg.fall_penalty}: must be >= 0")


@dataclass(frozen=True)
class RobotScales:
    v_char: float
    tau_char: float

    @classmethod
    def of(cls, layout: RobotLayout) -> RobotScales:
        leg = float(np.mean(layout.kinematics.l1 + layout.kinematics.l2))
        weight = layout.mass * 9.81
        return cls(math.sqrt(9.81 * leg), weight / 4 * leg / 2)


class CostAccumulator:
    """Sums the per-tick terms of a batch of K rollouts."""

    def __init__(self, cfg: CostConfig, layout: RobotLayout, k: int) -> None:
        self.cfg = cfg
        self.layout = layout
        scales = RobotScales.of(layout)
        self._scale = np.array([1.0 / scales.v_char, 1.0 / scales.v_char, 1.0 / (12 * scales.tau_char ** 2)])
        self.weights = np.array([cfg.w_dq, cfg.w_track, cfg.w_effort])
        self.sums = np.zeros((k, 3))

    def add_tick(self, datas: list, rot: np.ndarray, vel: np.ndarray, v_ref: np.ndarray, alpha: np.ndarray,
                 active: np.ndarray) -> None:
        """One control tick of N robots, after their physics step: the K branches of a label or
        the executed trajectory of a trial, so both measure J the same way. ``v_ref`` (N, >= 2)
        is the reference velocity the tick's command was made from, ``alpha`` (N,) its scale."""
        target = v_ref[:, :2] * (alpha[:, None] if self.cfg.tracking == "commanded" else 1.0)
        self.add(np.stack([d.sensordata for d in datas]), np.stack([d.actuator_force for d in datas]), vel, rot,
                 target, active)

    def add(self, sensordata: np.ndarray, actuator_force: np.ndarray, vel: np.ndarray, rot: np.ndarray,
            v_target: np.ndarray, active: np.ndarray) -> None:
        """One tick of stacked physics readings (rows of the K rollouts); inactive rows are skipped."""
        lay = self.layout
        slip = meas.stance_slip_speed_batch(sensordata, lay).sum(axis=1)
        err = v_target - meas.yaw_frame_velocity_batch(vel, rot)
        track = np.sqrt(err[:, 0] * err[:, 0] + err[:, 1] * err[:, 1])
        effort = meas.torque_effort_batch(actuator_force, lay)
        self.sums += np.where(active[:, None], np.stack([slip, track, effort], axis=1) * self._scale, 0.0)

    def result(self, horizon_ticks: int, fell: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(J [K], terms [K, 3]): means over the whole horizon (a fall stops accumulation)."""
        terms = self.sums / max(horizon_ticks, 1)
        return terms @ self.weights + np.where(fell, self.cfg.fall_penalty, 0.0), terms
