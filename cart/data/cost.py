"""The rollout cost J of a candidate sequence (paper eqs. 3-6), normalised per robot.

Per control tick (50 Hz):
    l_dq     = sum over stance feet of the contact point's tangential speed / v_char
    l_track  = ||v_target_xy - v_base_xy|| / v_char
    l_effort = ||tau||^2 / (12 tau_char^2)
with v_char = sqrt(g L) (the Froude speed of leg length L) and tau_char = (m g / 4) L / 2
(a quarter of the weight on a half-leg lever), so the three terms are of order one for
any robot and the weights compare. Each term is averaged over the candidate's horizon;
J = w . terms, plus ``fall_penalty`` if the candidate fell (its rollout stops there).
With ``w_rate`` > 0 a fourth term, not the paper's, joins them:
    l_rate   = ||omega_trunk||^2 / (g / L)
the squared roll, pitch and yaw rate in units of the pendulum rate sqrt(g / L).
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
RATE_TERM = "rate"
TRACKING = ("reference", "commanded")


def cost_terms(cfg: CostConfig) -> tuple[str, ...]:
    """The terms J sums under ``cfg`` (the stored ``cost_terms`` columns): the rate term only when weighted."""
    return TERMS + ((RATE_TERM,) if cfg.w_rate > 0 else ())


def cost_weights(cfg: CostConfig) -> np.ndarray:
    """The weight of each of :func:`cost_terms` (the order of the stored ``cost_terms`` columns)."""
    return np.array([cfg.w_dq, cfg.w_track, cfg.w_effort] + ([cfg.w_rate] if cfg.w_rate > 0 else []))


def total_cost(terms: np.ndarray, fell: np.ndarray, cfg: CostConfig) -> np.ndarray:
    """J from the terms (``[..., len(cost_terms(cfg))]``) and whether each rollout fell: w . terms,
    plus ``fall_penalty`` for a fall. Labels store both, so other weights re-price them without a rollout."""
    return np.asarray(terms, dtype=np.float64) @ cost_weights(cfg) + np.where(fell, cfg.fall_penalty, 0.0)


def validate_cost(cfg: CostConfig) -> None:
    weights = {"cost.w_dq": cfg.w_dq, "cost.w_track": cfg.w_track, "cost.w_effort": cfg.w_effort,
               "cost.w_rate": cfg.w_rate}
    negative = [k for k, w in weights.items() if w < 0]
    if negative:
        raise ConfigError(f"{negative[0]}={weights[negative[0]]}: cost weights must be >= 0")
    if not any(weights.values()):
        raise ConfigError("cost.w_dq, cost.w_track, cost.w_effort, cost.w_rate: all zero; at least one weight "
                          "must be > 0")
    if cfg.tracking not in TRACKING:
        raise ConfigError(f"cost.tracking={cfg.tracking!r}: allowed: {', '.join(TRACKING)}")
    if cfg.fall_penalty < 0:
        raise ConfigError(f"cost.fall_penalty={cfg.fall_penalty}: must be >= 0")


@dataclass(frozen=True)
class RobotScales:
    v_char: float
    tau_char: float
    omega_char: float = 1.0  # sqrt(g / L): the rate a leg-length pendulum swings at

    @classmethod
    def of(cls, layout: RobotLayout) -> RobotScales:
        leg = float(np.mean(layout.kinematics.l1 + layout.kinematics.l2))
        weight = layout.mass * 9.81
        return cls(math.sqrt(9.81 * leg), weight / 4 * leg / 2, math.sqrt(9.81 / leg))


class CostAccumulator:
    """Sums the per-tick terms of a batch of K rollouts."""

    def __init__(self, cfg: CostConfig, layout: RobotLayout, k: int) -> None:
        self.cfg = cfg
        self.layout = layout
        scales = RobotScales.of(layout)
        self.rate = cfg.w_rate > 0
        scale = [1.0 / scales.v_char, 1.0 / scales.v_char, 1.0 / (12 * scales.tau_char ** 2)]
        if self.rate:
            scale.append(1.0 / scales.omega_char ** 2)
        self._scale = np.array(scale)
        self.sums = np.zeros((k, len(scale)))

    def add_tick(self, datas: list, rot: np.ndarray, vel: np.ndarray, v_ref: np.ndarray, alpha: np.ndarray,
                 active: np.ndarray) -> None:
        """One control tick of N robots, after their physics step: the K branches of a label or
        the executed trajectory of a trial, so both measure J the same way. ``v_ref`` (N, >= 2)
        is the reference velocity the tick's command was made from, ``alpha`` (N,) its scale."""
        target = v_ref[:, :2] * (alpha[:, None] if self.cfg.tracking == "commanded" else 1.0)
        omega = np.stack([meas.base_angular_velocity(d, self.layout) for d in datas]) if self.rate else None
        self.add(np.stack([d.sensordata for d in datas]), np.stack([d.actuator_force for d in datas]), vel, rot,
                 target, active, omega)

    def add(self, sensordata: np.ndarray, actuator_force: np.ndarray, vel: np.ndarray, rot: np.ndarray,
            v_target: np.ndarray, active: np.ndarray, omega: np.ndarray | None = None) -> None:
        """One tick of stacked physics readings (rows of the K rollouts); inactive rows are skipped.
        ``omega`` (N, 3): trunk roll, pitch, yaw rates, read only for the rate term."""
        lay = self.layout
        slip = meas.stance_slip_speed_batch(sensordata, lay).sum(axis=1)
        err = v_target - meas.yaw_frame_velocity_batch(vel, rot)
        track = np.sqrt(err[:, 0] * err[:, 0] + err[:, 1] * err[:, 1])
        effort = meas.torque_effort_batch(actuator_force, lay)
        terms = [slip, track, effort]
        if self.rate:
            if omega is None:
                raise ValueError("CostAccumulator.add: cost.w_rate > 0 needs the trunk rates (omega)")
            terms.append((omega * omega).sum(axis=1))
        self.sums += np.where(active[:, None], np.stack(terms, axis=1) * self._scale, 0.0)

    def result(self, horizon_ticks: int, fell: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(J [K], terms [K, len(cost_terms)]): means over the whole horizon (a fall stops accumulation)."""
        terms = self.sums / max(horizon_ticks, 1)
        return total_cost(terms, fell, self.cfg), terms
