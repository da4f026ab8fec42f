# ruff: noqa: I001  (cart must be imported before mujoco)
"""Along one closed-loop run of CART: what its labels would have said at every decision.

At each decision, before CART's command is applied, the K-branch labeller rolls every candidate out
from the true state (the oracle's view); the file keeps, per constant command, its labelled cost
minus the nominal's beside CART's predicted advantage, whether it fell beside the predicted fall
probability, and the tracking term of each. It tells a command CART holds because its model is
wrong there (the labels prefer another) from one the labels themselves prefer (then the cost, e.g.
its horizon, is what to change). Writes benchmarks/results/labels_along_run.json.

    python benchmarks/labels_along_run.py ckpt=CART.pt [seed=N[,N...]] [decisions=N] [label_seq_len=N]
        [result=STEM] [study overrides ...]

The config is the paradox study's (``experiment=go2_paradox terrain=grass_ice``, ``eval.hold=true``,
...); ``seed`` defaults to the study's first held-out comparison course (``study.seed_offset`` + 2000),
``decisions`` to 70; several seeds drive one run each, the per-surface summary pooled over them
(each decision tagged with its course's seed). ``label_seq_len=N`` labels the same commands held
over N decisions instead of CART's own sequences (a longer look-ahead than the one CART was trained
on; the run is CART's either way).
"""

from __future__ import annotations

import cart  # noqa: F401  (first: selects MUJOCO_GL=egl before mujoco picks a GL backend)

from collections import Counter
from dataclasses import replace

import numpy as np
import torch
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from evaluation_bench import ROOT, check_stem, run, split_arg, write_result
from command_line import rerun_command

from cart.data.cost import TERMS
from cart.errors import ConfigError
from cart.eval.checkpoints import load_checkpoint
from cart.eval.closed_loop import run_trial
from cart.eval.eval_config import course_seeds
from cart.eval.policies import CartPolicy, Situation, selection_rule
from cart.eval.paradox import constant_commands
from cart.tss import SequenceLibrary, build_library

TRACK = TERMS.index("track")  # the tracking column of the labels' cost terms


class LabelledCart:
    """CART, with every decision's labels (taken from the state it decides in) kept beside its
    prediction; ``labels`` is the library labelled (CART's own, or its commands over another horizon)."""

    def __init__(self, policy: CartPolicy, labels: SequenceLibrary) -> None:
        self.policy, self.labels = policy, labels
        self.name, self.last_scores, self.last_context = policy.name, None, None
        held = constant_commands(labels.sequences)
        self.commands, self.constants = [list(c) for c in held], list(held.values())
        # the same commands in CART's library, where its prediction is
        own = constant_commands(policy.model.sequences.cpu().numpy())
        self.predicted_as = [own[c] for c in held]
        self.rows: list[dict] = []

    def choose(self, episode: Situation, rng: np.random.Generator, blind: bool) -> tuple[float, float, int]:
        labels = episode.brancher.label(self.labels)
        alpha, dh, k = self.policy.choose(episode, rng, blind)
        out, nominal = self.policy.last_outputs, self.labels.nominal_index
        self.rows.append({"alpha": alpha, "dh": dh,
                          "label": [float(labels.costs[i] - labels.costs[nominal]) for i in self.constants],
                          "label_fell": [bool(labels.fell[i]) for i in self.constants],
                          "predicted": ([float(out["advantage"][0, i]) for i in self.predicted_as]
                                        if "advantage" in out else None),
                          "predicted_fall": ([float(torch.sigmoid(out["fall_logit"][0, i])) for i in self.predicted_as]
                                             if "fall_logit" in out else None),
                          "tracking": [float(labels.terms[i][TRACK]) for i in self.constants]})
        return alpha, dh, k


def with_surfaces(rows: list[dict], trial: dict) -> list[dict]:
    """``rows`` with the "look/feel" under the base at each decision (the trial's ``surface_profile``)."""
    return [{"surface": s, **r} for r, s in zip(rows, trial["surface_profile"], strict=True)]


def surface_summary(rows: list[dict], commands: list[list[float]]) -> dict:
    """Per surface: CART's mean applied alpha; how often the labels' and the prediction's cheapest
    constant command is each one, and how often they agree; each command's mean label and predicted
    advantage (J against the nominal's), its labels' fall rate and mean predicted fall probability,
    and its tracking term."""
    out = {}
    name = [f"{a:.2f},{dh:+.2f}" for a, dh in commands]

    def per_command(values: list[list[float]]) -> dict[str, float]:
        return dict(zip(name, np.mean(values, axis=0).tolist(), strict=True))

    for surface in sorted({r["surface"] for r in rows}):
        mine = [r for r in rows if r["surface"] == surface]
        label_best = [int(np.argmin(r["label"])) for r in mine]
        entry = {"decisions": len(mine), "commanded_alpha": float(np.mean([r["alpha"] for r in mine])),
                 "label_best": {name[i]: n / len(mine) for i, n in sorted(Counter(label_best).items())},
                 "mean_label": per_command([r["label"] for r in mine]),
                 "label_fall_rate": per_command([r["label_fell"] for r in mine]),
                 "tracking": per_command([r["tracking"] for r in mine])}
        if mine[0]["predicted_fall"] is not None:
            entry["mean_predicted_fall"] = per_command([r["predicted_fall"] for r in mine])
        if mine[0]["predicted"] is not None:
            predicted_best = [int(np.argmin(r["predicted"])) for r in mine]
            entry["predicted_best"] = {name[i]: n / len(mine) for i, n in sorted(Counter(predicted_best).items())}
            entry["mean_predicted"] = per_command([r["predicted"] for r in mine])
            entry["agreement"] = float(np.mean([a == b for a, b in zip(label_best, predicted_best, strict=True)]))
        out[surface] = entry
    return out


def main(argv: list[str]) -> dict:
    stem, rest = split_arg(argv, "result", "labels_along_run")
    seed_text, rest = split_arg(rest, "seed", "")
    horizon_text, rest = split_arg(rest, "label_seq_len", "")
    decisions_text, overrides = split_arg(rest, "decisions", "70")
    check_stem("result=", stem)
    try:
        decisions = int(decisions_text)
        seeds = [int(x) for x in seed_text.split(",")] if seed_text else None
        horizon = int(horizon_text) if horizon_text else None
    except ValueError:
        raise ConfigError(f"seed={seed_text!r} / decisions={decisions_text!r} / label_seq_len={horizon_text!r}: "
                          "integers (seed: one or more, comma-separated)") from None
    if horizon is not None and horizon < 1:
        raise ConfigError(f"label_seq_len={horizon}: must be >= 1 (decisions of look-ahead per label)")
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("studies/snow_grass", overrides=overrides)
    if not cfg.ckpt:
        raise ConfigError("ckpt: give the CART model to drive (ckpt=PATH/model.pt)")
    seeds = [int(cfg.study.seed_offset) + 2000] if seeds is None else seeds
    tss = OmegaConf.to_object(cfg.tss)
    library = build_library(tss)
    labels = library if horizon is None else build_library(replace(tss, seq_len=horizon))
    model = load_checkpoint(cfg.ckpt, cfg)
    runs, rows = [], []
    for seed in seeds:  # one run per course, in order; its decisions tagged with the course
        policy = LabelledCart(CartPolicy(model, "cart", rule=selection_rule(cfg.eval)), labels)
        row = run_trial(cfg, library, policy, course_seeds(seed, cfg.difficulty), decisions,
                        warmup=int(cfg.data.warmup_decisions))
        runs.append({"seed": seed, "success": bool(row["success"]), "fell": bool(row["fell"]),
                     "distance": float(row["distance"]), "decisions": len(policy.rows)})
        rows += [{"seed": seed, **r} for r in with_surfaces(policy.rows, row)]
    result = write_result(stem, {"command": rerun_command(__file__, argv),
                                 "terrain": str(cfg.terrain.name), "seeds": seeds, "runs": runs,
                                 "selection_rule": selection_rule(cfg.eval).as_dict(), "label_seq_len": labels.seq_len,
                                 "commands": policy.commands, "surfaces": surface_summary(rows, policy.commands),
                                 "decisions": rows})
    return {k: result[k] for k in ("terrain", "runs", "surfaces")}


if __name__ == "__main__":
    run(main)
