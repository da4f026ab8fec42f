"""The evaluation's summary.md: the targets, paired verdicts, Table 1 and Table 2 per scenario."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cart.eval.paired import verdict
from cart.eval.statistics import (
    AXES,
    TARGETS,
    by_scenario,
    closed_loop_targets,
    improvements,
    method_summary,
    paired_against_baselines,
    scenario_label,
)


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
    targets = closed_loop_targets(rows)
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
        lines += ["## All scenarios pooled", ""] + _tables(method_summary(rows, n_boot=n_boot), "pooled")
    lines += ["## Per scenario", ""]
    for key, group in groups.items():
        lines += _tables(method_summary(group, n_boot=n_boot), scenario_label(*key))
    path.write_text("\n".join(lines) + "\n")
