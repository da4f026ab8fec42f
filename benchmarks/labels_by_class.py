# ruff: noqa: I001  (cart must be imported before mujoco)
"""Do the labels make the feel matter? Per "visual/physical" surface class of labelled samples:
each constant command's mean cost (95 % interval), fall rate within the horizon and share of
samples on which it is the cheapest; the same per first command, each sample's cheapest plan
starting with it standing for it (``labels_by_first_command``); and, for each model given, the
command its decision starts with there (offline, margin ``margin``, no hold) and its predicted
fall probability per command. A model that ranks like the labels' *typical* best ignores a feel
whose *expected* best differs.

    python benchmarks/labels_by_class.py [experiment=go2_powder ...training overrides] [ckpt=A.pt,B.pt]
        [source=probe|train] [samples=256] [difficulty=0.3] [margin=0] [out=DIR] [result=STEM] [figure=PNG]

``source=probe`` (default) labels ``samples`` samples at ``difficulty`` on probe courses no
training data comes from (the training config's world and labelling, ``terrain=...`` to choose the
course), generated under out=DIR and reused; ``source=train`` reads the training config's own
dataset (generated or completed as train.py would), on which the models' columns are in-sample.
Writes benchmarks/results/STEM.json (default labels_by_class) and a bar chart per class, docs/STEM.png.
"""

from __future__ import annotations

import cart  # noqa: F401  (first: selects MUJOCO_GL=egl before mujoco picks a GL backend)

from pathlib import Path

import numpy as np
import torch
from evaluation_bench import ROOT, check_stem, run, split_arg, split_out, write_result
from command_line import rerun_command
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from matplotlib.figure import Figure
from torch.utils.data import DataLoader

from cart.data.generation import generate
from cart.errors import ConfigError
from cart.eval.label_table import decision_table, first_command_table, first_commands, label_table
from cart.eval.offline_probe import generate_probe, load_samples, probe_config
from cart.eval.paradox import constant_commands
from cart.modules.model_io import load_model
from cart.modules.selection import expected_difference
from cart.tss import build_library, command_key

SOURCES = ("probe", "train")


def _number(key: str, text: str, kind: type):
    try:
        return kind(text)
    except ValueError:
        raise ConfigError(f"{key}={text!r}: must be a {kind.__name__}") from None


def surfaces_of(rows: list[dict], vocab: dict[str, list[str]]) -> list[str]:
    """Each decoded sample's "visual/physical" class name."""
    return [f"{vocab['visual'][int(r['visual'])]}/{vocab['physical'][int(r['physical'])]}" for r in rows]


@torch.no_grad()
def decisions(model, samples, margin: float) -> tuple[list[tuple[float, float]], dict[str, np.ndarray]]:
    """The first command of the model's chosen sequence per sample, and its per-candidate head
    outputs [N, K] where it has them: ``fall_prob``, ``advantage`` and ``expected_difference``."""
    model.eval()
    device = next(model.parameters()).device
    firsts, heads = [], {"fall_prob": [], "advantage": [], "expected_difference": []}
    for batch in DataLoader(samples, batch_size=64, shuffle=False):
        batch = {k: v.to(device) for k, v in batch.items()}
        chosen, out = model.choose(model.context(batch), margin)
        firsts += [command_key(*model.sequences[k, 0].tolist()) for k in chosen.tolist()]
        if "fall_logit" in out:
            heads["fall_prob"].append(torch.sigmoid(out["fall_logit"]).cpu().numpy())
        if "advantage" in out:
            heads["advantage"].append(out["advantage"].cpu().numpy())
            d = expected_difference(out["advantage"], torch.sigmoid(out["fall_logit"]), model.nominal_index,
                                    model.fall_cost)  # the rule's own d_k, at the model's price
            heads["expected_difference"].append(d.cpu().numpy())
    return firsts, {key: np.concatenate(parts) for key, parts in heads.items() if parts}


def plot(path: Path, labels: dict, models: dict) -> None:
    """A panel per surface class: how often each command is the labels' cheapest (grey) beside how
    often each model's decision starts with it (colours); the title gives the expected best."""
    names = sorted({c for row in labels.values() for c in row["commands"]})
    cols = min(len(labels), 6)
    rows = -(-len(labels) // cols)
    fig = Figure(figsize=(2.6 * cols, 2.8 * rows))
    grid = fig.subplots(rows, cols, sharey=True, squeeze=False).flatten()
    axes = grid[:len(labels)]
    for spare in grid[len(labels):]:
        spare.set_axis_off()
    width = 0.8 / (1 + len(models))
    x = np.arange(len(names))
    for ax, (surface, row) in zip(axes, labels.items(), strict=True):
        ax.bar(x, [row["commands"][c]["best_share"] for c in names], width, color="0.6", label="labels' cheapest")
        for i, (path_name, table) in enumerate(models.items(), start=1):
            chosen = table.get(surface, {}).get("chosen", {})
            ax.bar(x + i * width, [chosen.get(c, 0.0) for c in names], width, label=Path(path_name).parent.name)
        ax.set_xticks(x + 0.4 - width / 2, [c.split(",")[0] for c in names], fontsize=7)
        ax.set_title(f"{surface} (n={row['samples']})\nexpected best {row['expected_best'].split(',')[0]}", fontsize=8)
        ax.set_xlabel("alpha", fontsize=7)
    for ax in grid[::cols]:
        ax.set_ylabel("share of samples")
    axes[-1].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(argv: list[str]) -> dict:
    stem, rest = split_arg(argv, "result", "labels_by_class")
    ckpts, rest = split_arg(rest, "ckpt", "")
    source, rest = split_arg(rest, "source", "probe")
    samples_text, rest = split_arg(rest, "samples", "256")
    difficulty_text, rest = split_arg(rest, "difficulty", "0.3")
    margin_text, rest = split_arg(rest, "margin", "0")
    figure_text, rest = split_arg(rest, "figure", "")
    out, overrides = split_out(rest, ROOT / "outputs" / "labels_by_class")
    check_stem("result=", stem)
    figure = Path(figure_text) if figure_text else ROOT / "docs" / f"{stem}.png"
    if source not in SOURCES:
        raise ConfigError(f"source={source}: one of {', '.join(SOURCES)}")
    count, difficulty = _number("samples", samples_text, int), _number("difficulty", difficulty_text, float)
    margin = _number("margin", margin_text, float)
    if margin < 0:
        raise ConfigError(f"margin={margin_text}: must be >= 0 (J units)")
    paths = [Path(p) for p in ckpts.split(",") if p]
    for path in paths:
        if not path.is_file():
            raise ConfigError(f"ckpt={path}: no model file there (a train.py run's model.pt)")
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("train", overrides=overrides)
    library = build_library(OmegaConf.to_object(cfg.tss))
    if source == "probe":
        directory = generate_probe(probe_config(cfg, "episodes", count, difficulty, 1, out / "data"))
    else:
        directory = Path(generate(cfg)["dir"])
    samples = load_samples(directory)
    constants = constant_commands(library.sequences)
    rows = [samples[i] for i in range(len(samples))]  # decoded once, read for classes and labels
    surfaces = surfaces_of(rows, samples.vocab)
    costs, fell = np.stack([s["costs"].numpy() for s in rows]), np.stack([s["fell"].numpy() for s in rows])
    labels = label_table(costs, fell, surfaces, constants)
    by_first = first_command_table(costs, fell, surfaces, first_commands(library.sequences))
    device = torch.device("cuda" if torch.cuda.is_available() else "cpu")
    models, prices = {}, {}  # per model: its decisions per class; the J of a fall its rule uses
    for path in paths:
        model, card = load_model(path)
        if card.library_hash != library.content_hash:
            raise ConfigError(f"ckpt={path}: trained with TSS library {card.library_hash}, the samples hold "
                              f"{library.content_hash}; pass the overrides it was trained with")
        firsts, heads = decisions(model.to(device), samples, margin)
        models[str(path)] = decision_table(firsts, surfaces, heads.get("fall_prob"), constants,
                                           heads.get("advantage"), heads.get("expected_difference"))
        prices[str(path)] = model.fall_cost
    plot(figure, labels, models)
    result = {"command": rerun_command(__file__, argv),
              "source": source, "dataset": str(directory), "samples": len(samples),
              "difficulty": difficulty if source == "probe" else list(cfg.data.difficulty_range),
              "margin": margin, "in_sample": source == "train", "labels": labels,
              "labels_by_first_command": by_first, "models": models, "fall_cost": prices,
              "figure": str(figure.relative_to(ROOT)) if figure.is_relative_to(ROOT) else str(figure)}
    write_result(stem, result)
    return {"samples": len(samples), "classes": {s: {"samples": v["samples"], "expected_best": v["expected_best"],
                                                     "typical_best": v["typical_best"],
                                                     "expected_best_first": by_first[s]["expected_best"]}
                                                 for s, v in labels.items()}}


if __name__ == "__main__":
    run(main)
