"""Evaluation report: the paper's Table 1 / Table 2 shapes, average improvement, plots, CSV."""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from cart.eval.metrics import average_improvement  # noqa: E402
from cart.eval.paired import paired_comparison, verdict  # noqa: E402

AXES = ("roll", "pitch", "yaw")
ORACLES = ("oracle", "robust_oracle")  # upper bounds, not baselines


def write_csv(path: Path, rows: list[dict]) -> None:
    """Rows as CSV: every scalar key any row has (lists and dicts, e.g. profiles, are left out)."""
    keys = list(dict.fromkeys(k for r in rows for k in r if not isinstance(r[k], list | dict)))
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)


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


def paper_targets(rows: list[dict], method: str = "cart") -> dict[str, float]:
    """Issue 5's targets after the paper's simulation claims, CART against nominal.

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
        s = summarise(group, n_boot=1)
        gains.append(100.0 * (s[method]["success_rate"] - s["nominal"]["success_rate"]))
        imps.append(average_improvement([s["nominal"]["angular_rate_var"]], s[method]["angular_rate_var"]))
    pooled = summarise(rows, n_boot=1)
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


def _tables(summary: dict, heading: str) -> list[str]:
    lines = [f"### {heading}: success and time (Table 1)", "",
             "| method | trials | success rate (95 % CI) | completion time (s, successes) | distance in fixed time (m) "
             "| mean rollout cost | slip (m) |", "|---|---|---|---|---|---|---|"]
    for m, s in summary.items():
        lo, hi = s["success_ci"]
        lines.append(f"| {m} | {s['trials']} | {s['success_rate']:.2f} ({lo:.2f}-{hi:.2f}) | "
                     f"{s['time']:.2f} +- {s['time_std']:.2f} | {s['distance_in_time']:.2f} | {s['cost']:.4f} | "
                     f"{s['slip']:.2f} |")
    lines += ["", f"### {heading}: base oscillation, mean +- variance (Table 2)", "",
              "| method | " + " | ".join(f"{a} angle (rad)" for a in AXES) + " | "
              + " | ".join(f"{a} rate (rad/s)" for a in AXES) + " | rate var (95 % CI) |", "|---" * 8 + "|"]
    for m, s in summary.items():
        cells = [f"{s[f'{a}_mean']:.3f} +- {s[f'{a}_var']:.4f}" for a in AXES]
        cells += [f"{s[f'{a}_rate_mean']:.3f} +- {s[f'{a}_rate_var']:.4f}" for a in AXES]
        lo, hi = s["angular_rate_var_ci"]
        cells.append(f"{s['angular_rate_var']:.3f} ({lo:.3f}-{hi:.3f})")
        lines.append(f"| {m} | " + " | ".join(cells) + " |")
    for metric in ("angular_rate_var", "time"):
        imp = improvements(summary, metric=metric)
        if imp:
            lines += ["", f"Average improvement of CART in {metric} (paper's formula, %): "
                      + ", ".join(f"{k} {v:.1f}" for k, v in imp.items())]
    return lines + [""]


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


def _paired_lines(rows: list[dict], n_boot: int) -> list[str]:
    paired = paired_against_baselines(rows, n_boot=n_boot)
    if not paired:
        return []
    lines = ["## CART against each method, paired by course", "",
             "Each course is driven by every method; the 95 % CIs resample courses as pairs. A difference is "
             "significant when its CI excludes 0 (success) or 1 (rate-variance ratio).", ""]
    for base, cmp in paired.items():
        lines.append(f"- {verdict(cmp, 'cart', base)}")
        for terrain, sub in cmp["per_terrain"].items():
            if len(cmp["per_terrain"]) > 1:
                lines.append(f"  - {terrain}: {verdict(sub, 'cart', base)}")
    return lines + [""]


def write_markdown(path: Path, rows: list[dict], title: str, n_boot: int = 1000) -> None:
    """Pooled tables, the targets, paired comparisons, then Table 1 and Table 2 per scenario."""
    groups = by_scenario(rows)
    lines = [f"# Closed-loop evaluation: {title}", "",
             f"Scenarios: {', '.join(scenario_label(*k) for k in groups)}; trial seeds shared by every method.", ""]
    targets = paper_targets(rows)
    if targets:
        lines += ["## CART against nominal: the targets", "", "| quantity | measured | target | met |",
                  "|---|---|---|---|"]
        for k, v in targets.items():
            op, bound = TARGETS[k]
            met = bool(v >= bound if op == ">=" else v <= bound) if np.isfinite(v) else False
            lines.append(f"| {k} | {v:.3f} | {op} {bound:g} | {'yes' if met else 'no'} |")
        lines.append("")
    lines += _paired_lines(rows, n_boot)
    if len(groups) > 1:
        lines += ["## All scenarios pooled", ""] + _tables(summarise(rows, n_boot=n_boot), "pooled")
    lines += ["## Per scenario", ""]
    for key, group in groups.items():
        lines += _tables(summarise(group, n_boot=n_boot), scenario_label(*key))
    path.write_text("\n".join(lines) + "\n")


def plot_success_vs_difficulty(path: Path, rows: list[dict], n_boot: int = 1000) -> None:
    """Success rate (bootstrap 95 % CI) against difficulty, one panel per terrain."""
    terrains = list(dict.fromkeys(r["terrain"] for r in rows))
    fig, axes = plt.subplots(1, len(terrains), figsize=(3.6 * len(terrains), 3.2), sharey=True, squeeze=False)
    for ax, terrain in zip(axes[0], terrains, strict=True):
        sub = [r for r in rows if r["terrain"] == terrain]
        diffs = sorted({float(r["difficulty"]) for r in sub})
        for method in dict.fromkeys(r["method"] for r in sub):
            ys, lo, hi = [], [], []
            for d in diffs:
                s = summarise([r for r in sub if r["method"] == method and float(r["difficulty"]) == d],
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
    plt.close(fig)


def plot_rate_variance(path: Path, rows: list[dict], n_boot: int = 1000) -> None:
    """Angular-rate variance (bootstrap 95 % CI) per method, grouped by scenario."""
    groups = by_scenario(rows)
    methods = list(dict.fromkeys(r["method"] for r in rows))
    width = 0.8 / len(methods)
    fig, ax = plt.subplots(figsize=(max(5.0, 1.6 * len(groups) * max(1, len(methods) / 3)), 3.5))
    for j, method in enumerate(methods):
        xs, vs, err = [], [], []
        for i, group in enumerate(groups.values()):
            sub = [r for r in group if r["method"] == method]
            if not sub:
                continue
            s = summarise(sub, n_boot=n_boot)[method]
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
    plt.close(fig)


def plot_profile(path: Path, row: dict, decision_dt: float) -> None:
    t = np.arange(len(row["alpha_profile"])) * decision_dt
    fig, (a, b) = plt.subplots(2, 1, figsize=(6, 4), sharex=True)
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
    plt.close(fig)
