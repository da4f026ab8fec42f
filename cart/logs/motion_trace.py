"""The base's motion from a trial recorded with ``record=mcap``, tick by tick, and what it did in a
stretch of time: for looking at a fall (was anything different seconds before it?) beside another
method's run over the same ground."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cart.logs.mcap_log import read_messages
from cart.logs.ros2_messages import quat_wxyz
from cart.logs.trial_log import TOPICS

_WANTED = {k: TOPICS[k] for k in ("odometry", "foot_contacts", "surface", "decision_cost")}


@dataclass(frozen=True)
class MotionTrace:
    """Per tick (``t``, s): base position (odom frame), roll and pitch (rad), forward speed in the
    base frame, feet in contact and each foot's slip speed; per decision (``decision_t``) the
    "visual/physical" surface under the base; whether the trial ended in a fall."""

    t: np.ndarray
    position: np.ndarray
    roll: np.ndarray
    pitch: np.ndarray
    forward_speed: np.ndarray
    contact: np.ndarray
    slip: np.ndarray
    decision_t: np.ndarray
    surfaces: tuple[str, ...]
    fell: bool


def roll_pitch(wxyz: np.ndarray) -> tuple[float, float]:
    """Roll and pitch (rad) of a unit quaternion, in the ZYX convention of the live trial's own
    (``cart.sim.measurements.base_rpy``, which the logs layer may not import)."""
    w, x, y, z = wxyz
    return (float(np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))),
            float(np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))))


def read_motion(path: Path) -> MotionTrace:
    """The trace of one recorded trial (one-line :class:`cart.logs.mcap_log.LogError` for a file that
    is missing, unreadable or lacks a topic)."""
    m = read_messages(Path(path), _WANTED, optional=("decision_cost",))
    odom = [o for _, o in m["odometry"]]
    angles = np.array([roll_pitch(quat_wxyz(o.pose.pose.orientation)) for o in odom]).reshape(-1, 2)
    feet = [f for _, f in m["foot_contacts"]]
    return MotionTrace(
        t=np.array([t for t, _ in m["odometry"]], dtype=np.float64) * 1e-9,
        position=np.array([[o.pose.pose.position.x, o.pose.pose.position.y, o.pose.pose.position.z]
                           for o in odom]).reshape(-1, 3),
        roll=angles[:, 0], pitch=angles[:, 1],
        forward_speed=np.array([o.twist.twist.linear.x for o in odom]),
        contact=np.array([list(f.in_contact) for f in feet], dtype=bool),
        slip=np.array([list(f.slip_speed) for f in feet], dtype=np.float64),
        decision_t=np.array([t for t, _ in m["surface"]], dtype=np.float64) * 1e-9,
        surfaces=tuple(f"{s.visual}/{s.physical}" for _, s in m["surface"]),
        fell=any(c.fell for _, c in m["decision_cost"]))


def motion_stats(trace: MotionTrace, t0: float, t1: float) -> dict[str, float] | None:
    """What the base did over [t0, t1): the largest |roll| and |pitch|, the lowest base height, the
    mean forward speed, the mean number of feet down and the mean slip speed of feet in contact;
    None where the trace has no tick there."""
    s = (trace.t >= t0) & (trace.t < t1)
    if not s.any():
        return None
    down = trace.contact[s]
    stance = trace.slip[s][down]
    return {"max_abs_roll": float(np.abs(trace.roll[s]).max()), "max_abs_pitch": float(np.abs(trace.pitch[s]).max()),
            "min_height": float(trace.position[s, 2].min()), "forward_speed": float(trace.forward_speed[s].mean()),
            "feet_down": float(down.sum(axis=1).mean()),
            "stance_slip": float(stance.mean()) if stance.size else float("nan")}
