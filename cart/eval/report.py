"""Evaluation report: the paper's Table 1 / Table 2 shapes, average improvement, plots."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from cart.eval.metrics import average_improvement  # noqa: E402

AXES = ("roll", "pitch", "yaw")


def bootstrap_ci(values: np.ndarray, rng: np.random.Generator, n: int = 1000, q: float = 0.95) -> tuple[float, float]:
    """Percentile bootstrap interval of the mean."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return float("nan"), float("nan")
    means = rng.choice(v, size=(n, v.size), replace=True).mean(axis=1)
    return float(np.quantile(means, (1 - q) / 2)), float(np.quantile(means, (1 + q) / 2))


def summarise(rows: list[dict], seed: int = 0, n_boot: int = 1000) -> dict[str, dict[str, float]]:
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


def improvements(summary: dict[str, dict[str, float]], method: str = "cart",
                 metric: str = "angular_rate_var") -> dict[str, float]:
    """Average improvement (%) of ``method`` over each other method, and their mean."""
    if method not in summary:
        return {}
    others = [m for m in summary if m not in (method, "oracle")]
    per = {m: average_improvement([summary[m][metric]], summary[method][metric]) for m in others}
    if others:
        per["mean"] = average_improvement([summary[m][metric] for m in others], summary[method][metric])
    return per


def write_markdown(path: Path, summary: dict, scenario: str) -> None:
    lines = [f"# Closed-loop evaluation: {scenario}", "", "## Table 1: success and time", "",
             "| method | trials | success rate (95 % CI) | completion time (s, successes) | distance in fixed time (m) "
             "| mean rollout cost | slip (m) |", "|---|---|---|---|---|---|---|"]
    for m, s in summary.items():
        lo, hi = s["success_ci"]
        lines.append(f"| {m} | {s['trials']} | {s['success_rate']:.2f} ({lo:.2f}-{hi:.2f}) | "
                     f"{s['time']:.2f} +- {s['time_std']:.2f} | {s['distance_in_time']:.2f} | {s['cost']:.4f} | "
                     f"{s['slip']:.2f} |")
    lines += ["", "## Table 2: base oscillation (mean +- variance, averaged over trials)", "",
              "| method | " + " | ".join(f"{a} angle (rad)" for a in AXES) + " | "
              + " | ".join(f"{a} rate (rad/s)" for a in AXES) + " |", "|---" * 7 + "|"]
    for m, s in summary.items():
        cells = [f"{s[f'{a}_mean']:.3f} +- {s[f'{a}_var']:.4f}" for a in AXES]
        cells += [f"{s[f'{a}_rate_mean']:.3f} +- {s[f'{a}_rate_var']:.4f}" for a in AXES]
        lines.append(f"| {m} | " + " | ".join(cells) + " |")
    for metric in ("angular_rate_var", "time"):
        imp = improvements(summary, metric=metric)
        if imp:
            lines += ["", f"## Average improvement of CART in {metric} (paper's formula, %)", "",
                      "| baseline | improvement |", "|---|---|"] + [f"| {k} | {v:.1f} |" for k, v in imp.items()]
    path.write_text("\n".join(lines) + "\n")


def plot_rate_variance(path: Path, summary: dict) -> None:
    fig, ax = plt.subplots(figsize=(6, 3.5))
    methods = list(summary)
    values = [summary[m]["angular_rate_var"] for m in methods]
    cis = [summary[m]["angular_rate_var_ci"] for m in methods]
    err = np.array([[v - lo, hi - v] for v, (lo, hi) in zip(values, cis, strict=True)]).T
    ax.bar(methods, values, yerr=err, capsize=3, color="tab:orange")
    ax.set_ylabel("angular-rate variance (rad/s)^2")
    ax.set_title("Base oscillation per method")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_profile(path: Path, row: dict, decision_dt: float) -> None:
    t = np.arange(len(row["alpha_profile"])) * decision_dt
    fig, (a, b) = plt.subplots(2, 1, figsize=(6, 4), sharex=True)
    a.step(t, row["alpha_profile"], where="post")
    a.set_ylabel("alpha")
    b.step(t, row["dh_profile"], where="post", color="tab:green")
    b.set_ylabel("dh (m)")
    b.set_xlabel("time (s)")
    a.set_title(f"{row['method']}: commands of trial {row['trial']}")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
