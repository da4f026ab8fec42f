# ruff: noqa: I001  (cart must be imported before mujoco)
"""Would other cost weights change what the labels call best? A label stores each candidate's
cost terms (slip, tracking, effort) and whether it fell beside its J, so re-weighting re-prices
every sample without a rollout. For each combination of the given weights, per "visual/physical"
class of the training config's own dataset: each first command's mean cost (each sample's
cheapest plan starting with it, as ``labels_by_class``'s ``labels_by_first_command``), its fall
rate within the label, and the first command that is cheapest on average. Whether a recipe can
make the feel matter before a dataset is generated or a model trained for it.

    python benchmarks/label_weights.py [experiment=go2_drift_long_episodes ...training overrides]
        [w_track=1,2,3,5] [w_dq=...] [w_effort=...] [fall_penalty=5,2] [result=STEM]

A weight not given keeps the config's own; every combination of the lists is tabled. The terms
must reproduce the dataset's stored J at the config's own weights (checked; a dataset labelled
under another tracking mode would not). Writes benchmarks/results/STEM.json (default label_weights).
"""

from __future__ import annotations

import cart  # noqa: F401  (first: selects MUJOCO_GL=egl before mujoco picks a GL backend)

import dataclasses
import itertools
from pathlib import Path

import numpy as np
from evaluation_bench import ROOT, check_stem, number_list, run, split_arg, write_result
from command_line import rerun_command
from hydra import compose, initialize_config_dir
from labels_by_class import surfaces_of
from omegaconf import OmegaConf

from cart.config.schema import CostConfig
from cart.data.cost import total_cost, validate_cost
from cart.data.generation import generate
from cart.errors import ConfigError
from cart.eval.label_table import first_command_table, first_commands
from cart.eval.offline_probe import load_samples
from cart.tss import build_library

WEIGHTS = ("w_dq", "w_track", "w_effort", "fall_penalty")


def weight_grid(own: CostConfig, given: dict[str, str]) -> list[CostConfig]:
    """Every combination of the given weights; a weight not given keeps ``own``'s (each checked as
    ``cost.*`` is: no negative weight or price, not every weight zero)."""
    axes = {k: number_list(k, given[k]) if k in given else [getattr(own, k)] for k in WEIGHTS}
    grid = [dataclasses.replace(own, **dict(zip(WEIGHTS, combo, strict=True)))
            for combo in itertools.product(*axes.values())]
    for cfg in grid:
        validate_cost(cfg)
    return grid


def class_summary(table: dict[str, dict]) -> dict[str, dict]:
    """Per class of a first-command table: the cheapest first command on average, each one's mean J and falls."""
    return {surface: {"samples": row["samples"], "expected_best": row["expected_best"],
                      "mean_cost": {k: v["mean_cost"] for k, v in row["commands"].items()},
                      "fell": {k: v["fell"] for k, v in row["commands"].items()}}
            for surface, row in table.items()}


def main(argv: list[str]) -> dict:
    stem, rest = split_arg(argv, "result", "label_weights")
    given = {}
    for key in WEIGHTS:
        value, rest = split_arg(rest, key, "")
        if value:
            given[key] = value
    check_stem("result=", stem)
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("train", overrides=rest)
    own: CostConfig = OmegaConf.to_object(cfg.cost)
    grid = weight_grid(own, given)
    library = build_library(OmegaConf.to_object(cfg.tss))
    directory = Path(generate(cfg)["dir"])
    samples = load_samples(directory)
    rows = [samples[i] for i in range(len(samples))]
    surfaces = surfaces_of(rows, samples.vocab)
    terms = np.stack([s["cost_terms"].numpy() for s in rows])
    fell = np.stack([s["fell"].numpy() for s in rows])
    stored = np.stack([s["costs"].numpy() for s in rows])
    error = float(np.max(np.abs(total_cost(terms, fell, own) - stored) / np.maximum(np.abs(stored), 1e-3)))
    if error > 1e-4:
        raise ConfigError(f"{directory}: its cost terms under cost.* of this config give J {error:.1e} (relative) "
                          "away from the stored labels; compose the config the dataset was labelled with")
    starts = first_commands(library.sequences)
    tables = [{**{k: getattr(c, k) for k in WEIGHTS},
               "classes": class_summary(first_command_table(total_cost(terms, fell, c), fell, surfaces, starts))}
              for c in grid]
    result = {"command": rerun_command(__file__, argv), "dataset": str(directory), "samples": len(samples),
              "own": {k: getattr(own, k) for k in WEIGHTS}, "tracking": own.tracking,
              "reproduces_stored_j": error, "tables": tables}
    write_result(stem, result)
    return {"samples": len(samples), "best": [{**{k: t[k] for k in WEIGHTS},
                                               **{s: v["expected_best"] for s, v in t["classes"].items()}}
                                              for t in tables]}


if __name__ == "__main__":
    run(main)
