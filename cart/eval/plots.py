"""The evaluation's figures. Figures are built without pyplot, so importing this selects no
matplotlib backend and works headless anywhere."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from cart.eval.statistics import by_scenario, method_summary, scenario_label


def plot_success_vs_difficulty(path: Path, rows: list[dict], n_boot: int = 1000) -> None:
    """Success rate (bootstrap 95 % CI) against difficulty, one panel per terrain."""
    terrains = list(dict.fromkeys(r["terrain"] for r in rows))
    fig = Figure(figsize=(3.6 * len(terrains), 3.2))
    axes = fig.subplots(1, len(terrains), sharey=True, squeeze=False)
    for ax, terrain in zip(axes[0], terrains, strict=True):
        sub = [r for r in rows if r["terrain"] == terrain]
        diffs = sorted({float(r["difficulty"]) for r in sub})
        for method in dict.fromkeys(r["method"] for r in sub):
            ys, lo, hi = [], [], []
            for d in diffs:
                s = method_summary([r for r in sub if r["method"] == method and float(r["difficulty"]) == d],
                              n_boot=n_boot)[method]
                ys.append(s["success_rate"])
                lo.append(s["success_rate"] - s["success_ci"][0])
                hi.append(s["success_ci"][1] - s["success_rate"])
            ax.errorbar(diffs, ys, yerr=[lo, hi], marker="o", capsize=3, label=method)
        ax.set_title(terrain)
        ax.set_xlabel("difficulty")
        ax.set_ylim(-0.05, 1.05)
    axes[0][0].set_ylabel("success rate")
    axes[0][-1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def plot_rate_variance(path: Path, rows: list[dict], n_boot: int = 1000) -> None:
    """Angular-rate variance (bootstrap 95 % CI) per method, grouped by scenario."""
    groups = by_scenario(rows)
    methods = list(dict.fromkeys(r["method"] for r in rows))
    width = 0.8 / len(methods)
    fig = Figure(figsize=(max(5.0, 1.6 * len(groups) * max(1, len(methods) / 3)), 3.5))
    ax = fig.subplots()
    for j, method in enumerate(methods):
        xs, vs, err = [], [], []
        for i, group in enumerate(groups.values()):
            sub = [r for r in group if r["method"] == method]
            if not sub:
                continue
            s = method_summary(sub, n_boot=n_boot)[method]
            lo, hi = s["angular_rate_var_ci"]
            xs.append(i + (j - (len(methods) - 1) / 2) * width)
            vs.append(s["angular_rate_var"])
            err.append([s["angular_rate_var"] - lo, hi - s["angular_rate_var"]])
        ax.bar(xs, vs, width, yerr=np.array(err).T, capsize=2, label=method)
    ax.set_xticks(range(len(groups)), [scenario_label(*k) for k in groups], fontsize=8)
    ax.set_ylabel("angular-rate variance (rad/s)^2")
    ax.set_title("Base oscillation per method")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def plot_profile(path: Path, row: dict, decision_dt: float) -> None:
    """One trial's commands over time (alpha, dh), decisions taken blind shaded."""
    t = np.arange(len(row["alpha_profile"])) * decision_dt
    fig = Figure(figsize=(6, 4))
    a, b = fig.subplots(2, 1, sharex=True)
    a.step(t, row["alpha_profile"], where="post")
    a.set_ylabel("alpha")
    b.step(t, row["dh_profile"], where="post", color="tab:green")
    b.set_ylabel("dh (m)")
    b.set_xlabel("time (s)")
    for i, blind in enumerate(row.get("blind_profile", [])):
        if blind:  # shade the decisions taken with exteroception masked
            for axis in (a, b):
                axis.axvspan(i * decision_dt, (i + 1) * decision_dt, color="0.85", lw=0)
    a.set_title(f"{row['method']} on {row.get('terrain', '')}: commands of trial {row['trial']}")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
