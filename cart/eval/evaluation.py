"""A full closed-loop evaluation into a directory: run (or resume) the trials, then write
results.csv, profiles.json, summary.md and the plots, and return the JSON-line summary."""

from __future__ import annotations

import json
from pathlib import Path

from omegaconf import DictConfig

from cart.config.validate import validate_world
from cart.eval.csv_rows import write_csv
from cart.eval.eval_config import scenarios
from cart.eval.plots import plot_profile, plot_rate_variance, plot_success_vs_difficulty
from cart.eval.runner import run_trials
from cart.eval.statistics import closed_loop_targets, improvements, method_summary, paired_against_baselines
from cart.eval.tables import write_markdown

PROFILE_KEYS = ("alpha_profile", "dh_profile", "blind_profile", "surface_profile", "speed_profile")


def write_results(out_dir: Path, rows: list[dict]) -> None:
    write_csv(out_dir / "results.csv", rows)
    (out_dir / "profiles.json").write_text(json.dumps(
        [{k: r[k] for k in ("terrain", "difficulty", "method", "trial", *PROFILE_KEYS) if k in r} for r in rows]))


def report(cfg: DictConfig, rows: list[dict], out_dir: Path) -> dict:
    """results.csv, profiles.json, summary.md, plots; the JSON-line summary."""
    write_results(out_dir, rows)
    n_boot = int(cfg.eval.bootstrap)
    title = f"{cfg.robot.name}, {', '.join(f'{t} d={d:g}' for t, d in scenarios(cfg))}"
    write_markdown(out_dir / "summary.md", rows, title, n_boot)
    plot_rate_variance(out_dir / "angular_rate_variance.png", rows, n_boot)
    plot_success_vs_difficulty(out_dir / "success_vs_difficulty.png", rows, n_boot)
    first = next((r for r in rows if r["method"] == "cart"), rows[0])
    plot_profile(out_dir / "command_profile.png", first, float(cfg.tss.decision_dt))
    pooled = method_summary(rows, n_boot=n_boot)
    return {"methods": {m: {k: s[k] for k in ("success_rate", "time", "angular_rate_var", "cost")}
                        for m, s in pooled.items()},
            "avg_improvement": improvements(pooled), "targets": closed_loop_targets(rows),
            "paired": {b: {k: v for k, v in c.items() if k != "per_terrain"}
                       for b, c in paired_against_baselines(rows, n_boot=n_boot).items()},
            "dir": str(out_dir)}


def evaluate_rows(cfg: DictConfig, out_dir: Path, progress: bool = True) -> tuple[list[dict], dict]:
    """The trial rows and the JSON-line summary of a full evaluation into ``out_dir``."""
    validate_world(cfg)
    rows = run_trials(cfg, out_dir, progress)
    return rows, report(cfg, rows, out_dir)


def evaluate(cfg: DictConfig, out_dir: Path, progress: bool = True) -> dict:
    return evaluate_rows(cfg, out_dir, progress)[1]
