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
literal text; it makes the slowest command the cheapest almost everywhere).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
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
    """Sums the per-tick terms of one rollout."""

    def __init__(self, cfg: CostConfig, layout: RobotLayout) -> None:
        self.cfg = cfg
        self.layout = layout
        scales = RobotScales.of(layout)
        self._inv_v = 1.0 / scales.v_char
        self._inv_tau2 = 1.0 / (12 * scales.tau_char ** 2)
        self.weights = np.array([cfg.w_dq, cfg.w_track, cfg.w_effort])
        self.sums = np.zeros(3)
        self.ticks = 0

    def reset(self) -> None:
        self.sums[:] = 0.0
        self.ticks = 0

    def add_tick(self, data: mujoco.MjData, v_target: tuple[float, float]) -> None:
        lay = self.layout
        slip = float(meas.stance_slip_speed(data, lay).sum())
        v = meas.base_velocity_yaw_frame(data, lay)
        track = math.hypot(v_target[0] - v[0], v_target[1] - v[1])
        sums = self.sums
        sums[0] += slip * self._inv_v
        sums[1] += track * self._inv_v
        sums[2] += meas.torque_effort(data, lay) * self._inv_tau2
        self.ticks += 1

    def result(self, horizon_ticks: int, fell: bool) -> tuple[float, np.ndarray]:
        """(J, terms[3]): terms are means over the whole horizon (a fall stops accumulation)."""
        terms = self.sums / max(horizon_ticks, 1)
        cost = float(self.weights @ terms) + (self.cfg.fall_penalty if fell else 0.0)
        return cost, terms.copy()
