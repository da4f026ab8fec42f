"""``python -m cart.evaluate ckpt=PATH robot=anymal terrain=rough difficulty=0.8 eval.trials=20
eval.methods=[nominal,cart,oracle]``: closed-loop trials of each method on the same seeds
(disjoint from training) over the scenarios ``eval.terrains x eval.difficulties``, in
parallel processes and resumable; writes results.csv, summary.md and plots into the run
directory and prints one JSON line."""

from __future__ import annotations

import json
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

import cart.config.store  # noqa: F401  (registers the config schemas)
from cart.cli import run_cli
from cart.config.paths import CONF_DIR
from cart.config.run_record import record_run
from cart.config.validate import validate_world
from cart.errors import report_errors
from cart.eval.jsonsafe import json_safe
from cart.eval.report import (
    improvements,
    paired_against_baselines,
    paper_targets,
    plot_profile,
    plot_rate_variance,
    plot_success_vs_difficulty,
    summarise,
    write_csv,
    write_markdown,
)
from cart.eval.runner import check_directory, run_trials, scenarios, validate_eval

PROFILE_KEYS = ("alpha_profile", "dh_profile", "blind_profile")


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
    pooled = summarise(rows, n_boot=n_boot)
    return {"methods": {m: {k: s[k] for k in ("success_rate", "time", "angular_rate_var", "cost")}
                        for m, s in pooled.items()},
            "avg_improvement": improvements(pooled), "targets": paper_targets(rows),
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


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="evaluate")
@report_errors
def main(cfg: DictConfig) -> None:
    out_dir = Path(HydraConfig.get().runtime.output_dir)
    validate_world(cfg)
    validate_eval(cfg)
    check_directory(cfg, out_dir)  # all before anything is written into the run directory
    record_run(cfg, out_dir)
    print(json.dumps(json_safe(evaluate(cfg, out_dir))))


if __name__ == "__main__":
    run_cli(main)
