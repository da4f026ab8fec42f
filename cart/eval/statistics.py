"""Statistics over closed-loop trial rows: per-method summaries with bootstrap CIs, the paper's
average improvement, the closed-loop targets against nominal, paired comparisons."""

from __future__ import annotations

import numpy as np

from cart.eval.paired import paired_comparison

AXES = ("roll", "pitch", "yaw")
ORACLES = ("oracle", "robust_oracle")  # upper bounds, not baselines


def bootstrap_ci(values: np.ndarray, rng: np.random.Generator, n: int = 1000, q: float = 0.95) -> tuple[float, float]:
    """Percentile bootstrap interval of the mean."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return float("nan"), float("nan")
    means = rng.choice(v, size=(n, v.size), replace=True).mean(axis=1)
    return float(np.quantile(means, (1 - q) / 2)), float(np.quantile(means, (1 + q) / 2))


def method_summary(rows: list[dict], seed: int = 0, n_boot: int = 1000) -> dict[str, dict[str, float]]:
    """Per method: trials, success rate and angular-rate variance (bootstrap 95 % CIs), time, cost, slip,
    roll/pitch/yaw angle and rate mean and variance (each the mean over trials)."""
    rng = np.random.default_rng(seed)
    out: dict[str, dict[str, float]] = {}
    for method in dict.fromkeys(r["method"] for r in rows):
        rs = [r for r in rows if r["method"] == method]

        def col(key: str, rs: list[dict] = rs) -> np.ndarray:
            return np.array([r[key] for r in rs], dtype=float)

        success = col("success")
        times = col("completion_time")
        s = {"trials": len(rs), "success_rate": float(success.mean()),
             "time": float(np.nanmean(times)) if np.isfinite(times).any() else float("nan"),
             "time_std": float(np.nanstd(times)) if np.isfinite(times).any() else float("nan"),
             "distance_in_time": float(col("distance_in_time").mean()), "cost": float(np.nanmean(col("cost"))),
             "slip": float(col("slip").mean()), "angular_rate_var": float(col("angular_rate_var").mean())}
        s["success_ci"] = bootstrap_ci(success, rng, n_boot)
        s["angular_rate_var_ci"] = bootstrap_ci(col("angular_rate_var"), rng, n_boot)
        for axis in AXES:
            for kind in ("", "_rate"):
                s[f"{axis}{kind}_mean"] = float(col(f"{axis}{kind}_mean").mean())
                s[f"{axis}{kind}_var"] = float(col(f"{axis}{kind}_var").mean())
        out[method] = s
    return out


def command_activity(rows: list[dict]) -> dict[str, float]:
    """How a method uses the library, from each trial's per-decision first commands: the share of
    decisions that leave the nominal (1.0, 0.0) and the share whose command differs from the
    decision before (chatter); each the mean over trials that made at least two decisions."""
    deviates, switches = [], []
    for r in rows:
        alpha, dh = np.asarray(r.get("alpha_profile") or [], float), np.asarray(r.get("dh_profile") or [], float)
        if alpha.size < 2 or alpha.size != dh.size:
            continue
        command = np.stack([alpha, dh], axis=1)
        deviates.append(float(np.mean((alpha != 1.0) | (dh != 0.0))))
        switches.append(float(np.mean(np.any(command[1:] != command[:-1], axis=1))))
    if not deviates:
        return {"deviation_rate": float("nan"), "switch_rate": float("nan")}
    return {"deviation_rate": float(np.mean(deviates)), "switch_rate": float(np.mean(switches))}


def average_improvement(baseline_means: list[float] | np.ndarray, cart_mean: float) -> float:
    """The paper's Avg. Improvement (%) = (1/M) sum_i (X_i - X_CART) / X_i x 100 over M baselines.

    For metrics where lower is better (angular-rate variance, time); a baseline mean of 0
    has no defined relative improvement and makes the result NaN.
    """
    x = np.asarray(baseline_means, dtype=float)
    if x.size == 0:
        raise ValueError("average_improvement: needs at least one baseline")
    with np.errstate(divide="ignore", invalid="ignore"):
        return float(np.mean((x - cart_mean) / x) * 100.0)


def improvements(summary: dict[str, dict[str, float]], method: str = "cart",
                 metric: str = "angular_rate_var") -> dict[str, float]:
    """Average improvement (%) of ``method`` over each other method, and their mean."""
    if method not in summary:
        return {}
    others = [m for m in summary if m not in (method, *ORACLES)]
    per = {m: average_improvement([summary[m][metric]], summary[method][metric]) for m in others}
    if others:
        per["mean"] = average_improvement([summary[m][metric] for m in others], summary[method][metric])
    return per


def scenario_label(terrain: str, difficulty: float) -> str:
    return f"{terrain} d={difficulty:g}"


def by_scenario(rows: list[dict]) -> dict[tuple[str, float], list[dict]]:
    groups: dict[tuple[str, float], list[dict]] = {}
    for r in rows:
        groups.setdefault((r["terrain"], float(r["difficulty"])), []).append(r)
    return groups


def closed_loop_targets(rows: list[dict], method: str = "cart") -> dict[str, float]:
    """The closed-loop targets after the paper's simulation claims, CART against nominal.

    success_gain_pts: success rate (points) above nominal, averaged over scenarios;
    rate_var_improvement: the paper's formula on angular-rate variance, averaged over
    scenarios; time_ratio: completion time over successes, pooled; gap_closed: the
    fraction of the nominal-oracle rollout-cost gap CART closes, pooled.
    """
    methods = {r["method"] for r in rows}
    if not {method, "nominal"} <= methods:
        return {}
    gains, imps = [], []
    for group in by_scenario(rows).values():
        s = method_summary(group, n_boot=1)
        gains.append(100.0 * (s[method]["success_rate"] - s["nominal"]["success_rate"]))
        imps.append(average_improvement([s["nominal"]["angular_rate_var"]], s[method]["angular_rate_var"]))
    pooled = method_summary(rows, n_boot=1)
    out = {"success_gain_pts": float(np.mean(gains)), "rate_var_improvement": float(np.mean(imps)),
           "time_ratio": pooled[method]["time"] / pooled["nominal"]["time"]}
    if "oracle" in methods:
        out["gap_closed"] = gap_closed(pooled, method, "oracle")
    return out


def gap_closed(summary: dict, method: str, oracle: str) -> float:
    """Share of the nominal-to-``oracle`` rollout-cost gap that ``method`` closes (NaN without a gap)."""
    if oracle not in summary:
        return float("nan")
    gap = summary["nominal"]["cost"] - summary[oracle]["cost"]
    return (summary["nominal"]["cost"] - summary[method]["cost"]) / gap if gap > 0 else float("nan")


TARGETS = {"success_gain_pts": (">=", 5.0), "rate_var_improvement": (">=", 30.0), "time_ratio": ("<=", 1.05),
           "gap_closed": (">=", 0.5)}


def paired_against_baselines(rows: list[dict], method: str = "cart", n_boot: int = 1000,
                             seed: int = 0) -> dict[str, dict]:
    """``method`` against every baseline on the courses both drove: pooled and per terrain."""
    methods = list(dict.fromkeys(r["method"] for r in rows))
    if method not in methods:
        return {}
    rng = np.random.default_rng(seed)
    out = {}
    for base in (m for m in methods if m != method):
        cmp = paired_comparison(rows, method, base, rng, n_boot)
        cmp["per_terrain"] = {t: paired_comparison([r for r in rows if r["terrain"] == t], method, base, rng, n_boot)
                              for t in dict.fromkeys(r["terrain"] for r in rows)}
        out[base] = cmp
    return out
