"""Choosing CART's do-no-harm margin on validation courses, and storing it with the model.

For each candidate margin the model drives the validation courses (``eval.split=validation``,
never the test courses) of the evaluation's scenarios; the margin with the highest success
rate wins, ties broken by the lower mean rollout cost. The choice, the hold rule it was made
under (``eval.hold``) and the table behind it go into the checkpoint's card, where the runtime
policy reads them.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from omegaconf import DictConfig, open_dict

from cart.errors import ConfigError
from cart.eval.constant_line import Course, courses_of, line_score
from cart.eval.paradox import feel_switching
from cart.eval.runner import run_trials
from cart.eval.statistics import method_summary
from cart.eval.trial_store import check_directory
from cart.modules.model_io import load_model, set_selection


def margin_table(cfg: DictConfig, ckpt: Path, margins: list[float], trials: int, out_dir: Path,
                 progress: bool = True, line: list[list[dict]] | None = None) -> list[dict]:
    """Per candidate margin, the model's success rate, mean cost and angular-rate variance on
    ``trials`` validation courses per scenario (under ``cfg.eval.hold``), and on paradox tiles its
    ``switch_fraction`` (None where undefined), visits and feel share; with ``line`` (constant
    commands' rows on those courses, :func:`cart.eval.constant_line.constant_rows`) also its falls
    above their line (:func:`cart.eval.constant_line.line_score`); resumable in ``out_dir``."""
    if not margins or any(m < 0 for m in margins):
        raise ConfigError(f"selection.margins={list(margins)}: must be a non-empty list of margins >= 0 (J units)")
    model, _ = load_model(ckpt)
    if not model.heads:
        raise ConfigError("selection.margins: the model has no gain head (model.loss.gain_weight=0), so it "
                          "predicts no gain to compare with a margin; set selection.margins=[]")
    table = []
    courses = validation_courses(cfg, trials)
    for margin in margins:
        rows = run_trials(margin_run(cfg, ckpt, margin, trials), out_dir / f"margin_{margin:g}", progress)
        s = method_summary(rows, n_boot=1)["cart"]
        switching = feel_switching(rows, float(cfg.tss.decision_dt))
        table.append({"margin": float(margin), "success_rate": s["success_rate"], "cost": s["cost"],
                      "angular_rate_var": s["angular_rate_var"], "trials": len(rows),
                      # reported, not chosen on: on paradox courses, how the rule follows the feel
                      "switch_fraction": _finite(switching["switch_fraction"]),
                      "switch_visits": switching["switch_visits"], "feel_share": switching["feel_share"]})
        if line is not None:
            scored = line_score(rows, line, courses)
            table[-1].update({k: v for k, v in scored.items() if k != "line"})
    return table


def validation_courses(cfg: DictConfig, trials: int) -> list[Course]:
    """The courses a margin table of ``trials`` trials per scenario drives."""
    return courses_of(margin_run(cfg, Path("model.pt"), 0.0, trials), trials)


def margin_run(cfg: DictConfig, ckpt: Path, margin: float, trials: int) -> DictConfig:
    """The evaluation config that drives ``trials`` validation courses per scenario at ``margin``."""
    run = cfg.copy()
    with open_dict(run):
        run.ckpt = str(ckpt)
        run.eval.update(split="validation", methods=["cart"], trials=int(trials), margin=float(margin))
    return run


def check_margin_dirs(cfg: DictConfig, margins: list[float], trials: int, out_dir: Path) -> None:
    """Refuse, before any work, a margin table in ``out_dir`` that another config wrote: a run
    resumed with changed settings (e.g. more aggregation rounds) would otherwise meet it only
    after its rounds."""
    for margin in margins:
        directory = out_dir / f"margin_{margin:g}"
        try:  # the checkpoint is not part of a directory's fingerprint, so any path serves here
            check_directory(margin_run(cfg, Path("model.pt"), margin, trials), directory)
        except ConfigError:  # another config's table (this run's earlier settings) or an unreadable record
            raise ConfigError(f"selection.margins: {directory} holds a margin table this config did not write; "
                              f"move {out_dir} aside to choose the margin again, or set selection.margins=[] "
                              "(nothing was changed)") from None


def _finite(x: float) -> float | None:
    return x if math.isfinite(x) else None


CRITERIA = ("success", "line")  # what a rule is chosen on: courses crossed in time, falls above the constant line


def best_row(table: list[dict], criterion: str = "success") -> dict:
    """``success``: the highest success rate, ties broken by the lower mean rollout cost; ``line``:
    the fewest falls above the constant-command line (rows need ``falls_above_line``), ties broken
    the same way."""
    if criterion not in CRITERIA:
        raise ConfigError(f"criterion={criterion}: one of {', '.join(CRITERIA)}")
    if criterion == "line":
        return min(table, key=lambda r: (r["falls_above_line"], -r["success_rate"], r["cost"]))
    return max(table, key=lambda r: (r["success_rate"], -r["cost"]))


def choose_margin(cfg: DictConfig, ckpt: Path, margins: list[float], trials: int, out_dir: Path,
                  progress: bool = True) -> dict:
    """The chosen margin and the validation table; also stored in ``ckpt``'s card."""
    table = margin_table(cfg, ckpt, margins, trials, out_dir, progress)
    hold = cfg.eval.get("hold")  # the rule the margins ran under, stored with the one chosen
    hold = load_model(ckpt)[0].hold if hold is None else bool(hold)
    selection = {"margin": best_row(table)["margin"], "hold": hold, "chosen_on": "validation", "table": table}
    set_selection(ckpt, selection)
    (out_dir / "margin.json").write_text(json.dumps(selection, indent=2))
    return selection
