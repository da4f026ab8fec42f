# ruff: noqa: I001  (cart must be imported before mujoco)
"""Do the offline metrics predict closed-loop success? Every variant of a closed-loop ablation
table is scored offline on the same probe samples (courses no variant trained on, labelled
like its data), with the decision rule it drove by (heads, margin, fall gate); each offline metric is
then correlated across the variants with their paired closed-loop gains over nominal.

    python benchmarks/offline_vs_closed_loop.py ablation=STEM [probe.samples=320]
        [probe.difficulty=0.7] [probe.window=4] [out=DIR] [experiment=closed_loop ...]

``ablation=`` names a result of benchmarks/closed_loop_ablation.py (its variants' checkpoints,
margins and closed-loop gains); the other KEY=VALUE overrides compose the training config
whose world and labelling the probes take (default experiment=closed_loop). The probes
(``episodes``: whole episodes labelled as the base data; ``falls``: the decisions before the
nominal command's falls) are generated under out=DIR (default
benchmarks/results/offline_vs_closed_loop_run/) and reused. Writes
benchmarks/results/offline_vs_closed_loop.json and docs/offline_vs_closed_loop.png.
"""

from __future__ import annotations

import cart  # noqa: F401  (first: selects MUJOCO_GL=egl before mujoco picks a GL backend)

import json
from pathlib import Path

import numpy as np
import torch
from evaluation_bench import RESULTS, ROOT, run, split_out, write_result
from command_line import rerun_command
from hydra import compose, initialize_config_dir
from matplotlib.figure import Figure
from omegaconf import OmegaConf

from cart.errors import ConfigError
from cart.eval.correlation import correlation
from cart.eval.offline_probe import PROBE_KEYS, PROBES, generate_probe, load_samples, probe_config, probe_metrics
from cart.modules.model_io import load_model
from cart.tss import build_library

CLOSED_LOOP = ("success_gain_pts", "distance_gain_m", "rate_var_improvement")  # paired, against nominal
PLOTTED = (("falls", "fall_regret"), ("falls", "falls_vs_nominal"), ("episodes", "regret"),
           ("episodes", "deviates"))
PROBE_DEFAULTS = {"samples": 320, "difficulty": 0.7, "window": 4}


def parse(argv: list[str]) -> tuple[Path, str, dict, list[str]]:
    out, rest = split_out(argv, RESULTS / "offline_vs_closed_loop_run")
    ablation, probe, overrides = None, dict(PROBE_DEFAULTS), []
    for arg in rest:
        key, _, value = arg.partition("=")
        if key == "ablation":
            ablation = value
        elif key.startswith("probe."):
            name = key.split(".", 1)[1]
            if name not in probe:
                raise ConfigError(f"{key}: unknown; allowed probe.{', probe.'.join(PROBE_DEFAULTS)}")
            try:
                probe[name] = type(PROBE_DEFAULTS[name])(value)
            except ValueError:
                raise ConfigError(f"{key}={value!r}: must be a {type(PROBE_DEFAULTS[name]).__name__}") from None
        else:
            overrides.append(arg)
    if not ablation:
        raise ConfigError("ablation: name a result of benchmarks/closed_loop_ablation.py, e.g. "
                          "ablation=closed_loop_ablation_all")
    return out, ablation, probe, overrides or ["experiment=closed_loop"]


def read_ablation(stem: str) -> dict:
    path = RESULTS / f"{stem}.json"
    try:
        variants = json.loads(path.read_text())["variants"]
    except (OSError, json.JSONDecodeError, KeyError) as err:
        raise ConfigError(f"ablation={stem}: {path} is not a closed-loop ablation result ({err})") from None
    missing = [name for name, v in variants.items() if not Path(v["ckpt"]).is_file()]
    if missing:
        raise ConfigError(f"ablation={stem}: checkpoints not on this machine for {missing}")
    return distinct_rules(variants)


def distinct_rules(variants: dict) -> dict:
    """One variant per decision rule (checkpoint, margin, fall gate): a table may name the stored margin
    twice (``NAME=CKPT`` and ``NAME=CKPT@MARGIN``), and a repeat would count twice in a correlation."""
    seen, out = set(), {}
    for name, v in variants.items():
        rule = (str(Path(v["ckpt"]).resolve()), round(float(v["margin"]), 9), v.get("fall_gate"))
        if rule not in seen:
            seen.add(rule)
            out[name] = v
    return out


def plot(path: Path, table: dict, correlations: dict) -> None:
    """A row per closed-loop quantity, a column per offline metric; rho and its CI in each title."""
    rows = (("success_gain_pts", "success gain (points)"), ("rate_var_improvement", "rate-var. improvement (%)"))
    fig = Figure(figsize=(3.3 * len(PLOTTED), 3.0 * len(rows)))
    axes = fig.subplots(len(rows), len(PLOTTED), sharey="row", squeeze=False)
    for r, (quantity, label) in enumerate(rows):
        ys = [v["closed_loop"][quantity] for v in table.values()]
        for ax, (probe, key) in zip(axes[r], PLOTTED, strict=True):
            ax.scatter([v["offline"][probe][key] for v in table.values()], ys, s=16)
            c = correlations[probe][key][quantity]
            ax.set_title(f"{probe}: {key}  rho {c['spearman']:+.2f}\n95 % CI [{c['spearman_ci95'][0]:+.2f}, "
                         f"{c['spearman_ci95'][1]:+.2f}]", fontsize=8)
            ax.axhline(0.0, color="grey", lw=0.6)
            if r == len(rows) - 1:
                ax.set_xlabel(key)
        axes[r][0].set_ylabel(label)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(argv: list[str]) -> dict:
    out, stem, probe, overrides = parse(argv)
    variants = read_ablation(stem)
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("train", overrides=overrides)
    library_hash = build_library(OmegaConf.to_object(cfg.tss)).content_hash
    samples = {name: load_samples(generate_probe(probe_config(cfg, name, probe["samples"], probe["difficulty"],
                                                              probe["window"], out / "data")))
               for name in PROBES}
    device = torch.device("cuda" if torch.cuda.is_available() else "cpu")
    table = {}
    for name, v in variants.items():
        model, card = load_model(v["ckpt"])
        if card.library_hash != library_hash:
            raise ConfigError(f"{name}: {v['ckpt']} was trained with TSS library {card.library_hash}, the probes "
                              f"hold {library_hash}; pass the tss.* overrides it was trained with")
        model.to(device)
        gate = v.get("fall_gate")
        table[name] = {"ckpt": v["ckpt"], "margin": v["margin"], "fall_gate": gate,
                       "closed_loop": {k: v.get(k, float("nan")) for k in CLOSED_LOOP},
                       "offline": {p: probe_metrics(model, samples[p], float(v["margin"]), gate) for p in PROBES}}
    rng = np.random.default_rng(0)
    correlations = {p: {key: {c: correlation([t["offline"][p][key] for t in table.values()],
                                             [t["closed_loop"][c] for t in table.values()], rng)
                              for c in CLOSED_LOOP} for key in PROBE_KEYS} for p in PROBES}
    figure = ROOT / "docs" / "offline_vs_closed_loop.png"
    plot(figure, table, correlations)
    result = {"command": rerun_command(__file__, argv),
              "ablation": stem, "probe": {**probe, "samples_per_probe": {p: len(s) for p, s in samples.items()}},
              "variants": table, "correlations": correlations, "figure": str(figure.relative_to(ROOT))}
    return write_result("offline_vs_closed_loop", result)


if __name__ == "__main__":
    run(main)
