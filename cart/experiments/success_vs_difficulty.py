"""Paper Fig. 5: success rate per method against difficulty on box, rough, slope up, slope down.

``python -m cart.experiments.success_vs_difficulty ckpt=PATH``: the closed-loop
evaluation (cart.eval.evaluation) over ``eval.terrains x eval.difficulties``; adds
success_by_difficulty.csv and a success table per terrain to summary.md.
"""

from __future__ import annotations

from pathlib import Path

from omegaconf import DictConfig

from cart.eval.csv_rows import write_csv
from cart.eval.evaluation import evaluate_rows
from cart.eval.statistics import by_scenario, method_summary
from cart.experiments import Study, run_study
from cart.experiments.common import markdown_table, require_list


def validate(cfg: DictConfig, out: Path) -> None:
    from cart.config.validate import validate_world
    from cart.eval.eval_config import validate_eval
    from cart.eval.trial_store import check_directory

    require_list(cfg.eval.terrains, "eval.terrains")
    require_list(cfg.eval.difficulties, "eval.difficulties", 0.0)
    validate_world(cfg)
    validate_eval(cfg)
    check_directory(cfg, out)  # another config's evaluation there is refused before .hydra/ is written


def run(cfg: DictConfig, out: Path, progress: bool = True) -> tuple[list[dict], dict]:
    """The evaluation's trial rows (resumable in ``out``) and its own report, written there."""
    return evaluate_rows(cfg, out, progress)


def report(cfg: DictConfig, evaluated: tuple[list[dict], dict], out: Path) -> dict:
    rows, result = evaluated
    terrains = list(cfg.eval.terrains)
    table = [{"terrain": terrain, "difficulty": d, "method": m, "trials": s["trials"],
              "success_rate": s["success_rate"], "ci_low": s["success_ci"][0], "ci_high": s["success_ci"][1]}
             for (terrain, d), group in by_scenario(rows).items()
             for m, s in method_summary(group, n_boot=int(cfg.eval.bootstrap)).items()]
    write_csv(out / "success_by_difficulty.csv", table)
    methods = list(dict.fromkeys(t["method"] for t in table))
    lines = ["", "## Success rate against difficulty (paper Fig. 5; success_vs_difficulty.png)", ""]
    for terrain in terrains:
        diffs = sorted({t["difficulty"] for t in table if t["terrain"] == terrain})
        cells = [[m, *(next(t["success_rate"] for t in table if t["terrain"] == terrain and t["method"] == m
                             and t["difficulty"] == d) for d in diffs)] for m in methods]
        lines += [f"### {terrain}", "", *markdown_table(["method", *(f"d={d:g}" for d in diffs)], cells), ""]
    with open(out / "summary.md", "a") as f:
        f.write("\n".join(lines))
    return {"dir": str(out), "success_rate": {m: s["success_rate"] for m, s in result["methods"].items()},
            "targets": result["targets"]}


STUDY = Study("success_vs_difficulty", validate, run, report)


def main() -> None:
    run_study(STUDY)


if __name__ == "__main__":
    main()
