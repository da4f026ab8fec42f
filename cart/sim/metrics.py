"""Episode metrics as pure numpy functions of logged per-tick arrays (no simulator import)."""

from __future__ import annotations

import numpy as np


def mean_var(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-column mean and variance of a (T, k) series; NaN when empty."""
    x = np.asarray(x, dtype=float)
    if x.size == 0:
        k = x.shape[1] if x.ndim == 2 else 1
        return np.full(k, np.nan), np.full(k, np.nan)
    return x.mean(axis=0), x.var(axis=0)


def stance_slip(slip_speed: np.ndarray, dt: float) -> float:
    """Total tangential displacement (m) of stance contact points, summed over feet."""
    return float(np.asarray(slip_speed).sum() * dt)


def tracking_error(v_cmd: np.ndarray, v_base: np.ndarray) -> float:
    """Mean ||v_cmd_xy - v_base_xy|| (m/s)."""
    if len(v_cmd) == 0:
        return float("nan")
    return float(np.linalg.norm(np.asarray(v_cmd) - np.asarray(v_base), axis=1).mean())


def mean_effort(effort: np.ndarray) -> float:
    """Mean ||tau||^2 (N^2 m^2) per tick."""
    return float(np.mean(effort)) if len(effort) else float("nan")


def completion_time(success: bool, time: float) -> float:
    """Time to the goal for a successful run, NaN otherwise (Table 1 averages successes)."""
    return float(time) if success else float("nan")


def distance_in_time(t: np.ndarray, x: np.ndarray, horizon: float) -> float:
    """Forward distance covered within the first ``horizon`` seconds."""
    t, x = np.asarray(t), np.asarray(x)
    if len(t) == 0:
        return 0.0
    idx = int(np.searchsorted(t, horizon, side="right")) - 1
    return float(x[max(idx, 0)] - x[0])


def episode_metrics(log: dict[str, np.ndarray], dt: float, success: bool, fell: bool,
                    distance_horizon: float = 10.0) -> dict[str, float]:
    """The paper's per-run numbers from a traversal log (see :class:`cart.sim.task.EpisodeLog`)."""
    rpy_mean, rpy_var = mean_var(log["rpy"])
    rate_mean, rate_var = mean_var(log["angvel"])
    t = log["t"]
    duration = float(t[-1]) if len(t) else 0.0
    out = {
        "fell": bool(fell),
        "success": bool(success),
        "time": duration,
        "completion_time": completion_time(success, duration),
        "distance": float(log["x"][-1] - log["x"][0]) if len(t) else 0.0,
        "distance_in_time": distance_in_time(t, log["x"], distance_horizon),
        "slip": stance_slip(log["slip"], dt),
        "tracking_error": tracking_error(log["v_cmd"], log["v_base"]),
        "effort": mean_effort(log["effort"]),
    }
    for i, axis in enumerate(("roll", "pitch", "yaw")):
        out[f"{axis}_mean"], out[f"{axis}_var"] = float(rpy_mean[i]), float(rpy_var[i])
        out[f"{axis}_rate_mean"], out[f"{axis}_rate_var"] = float(rate_mean[i]), float(rate_var[i])
    out["angular_rate_var"] = float(np.mean(rate_var))
    return out
