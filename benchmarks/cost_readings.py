# ruff: noqa: I001  (cart must be imported before mujoco)
"""Which tracking reading of the rollout cost to default to (paper eq. 5).

For each terrain, walks a few labelled episodes and, at every decision, labels all
candidates under both readings from the same state: ``commanded`` (||alpha v_ref - v||,
the paper's text) and ``reference`` (||v_ref - v||). Reports how often the cheapest
candidate is the slowest alpha, and the distribution of the cheapest alpha. Writes
benchmarks/results/cost_readings.json.

    python benchmarks/cost_readings.py [--decisions 12] [--episodes 2]
"""

from __future__ import annotations

import cart  # noqa: F401  (first: selects MUJOCO_GL=egl before mujoco picks a GL backend)

import argparse
import dataclasses
import json
from collections import Counter
from pathlib import Path

import numpy as np
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

import cart.config.store  # noqa: F401
from cart.data.collect import Episode, episode_seeds
from cart.tss import build_library

CONF = Path(__file__).resolve().parents[1] / "conf"
TERRAINS = ["flat", "rough", "boxes", "slope_up", "slope_down", "snow_grass"]


def readings(terrain: str, decisions: int, episodes: int) -> dict:
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("generate", overrides=[f"terrain={terrain}"])
    library = build_library(OmegaConf.to_object(cfg.tss))
    data = OmegaConf.to_object(cfg.data)
    slowest = min(float(a) for a in cfg.tss.alphas)
    best = {"commanded": [], "reference": []}
    for e in range(episodes):
        ep = Episode(cfg, library, episode_seeds(data, 0, e))
        base = ep.brancher.cost_cfg
        ep.act(1.0, 0.0)
        for _ in range(decisions):
            if ep.done:
                break
            for mode in best:
                ep.brancher.cost_cfg = dataclasses.replace(base, tracking=mode)
                ep.brancher.commanded = mode == "commanded"
                labels = ep.brancher.label(library)
                best[mode].append(round(float(library.sequences[int(np.argmin(labels.costs)), 0, 0]), 3))
            ep.act(1.0, 0.0)
        ep.task.close()
    return {mode: {"decisions": len(a), "slowest_is_best": float(np.mean(np.isclose(a, slowest))),
                   "best_alpha_counts": {str(k): v for k, v in sorted(Counter(a).items())}}
            for mode, a in best.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--decisions", type=int, default=12)
    parser.add_argument("--episodes", type=int, default=2)
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results" / "cost_readings.json")
    args = parser.parse_args()
    result = {t: readings(t, args.decisions, args.episodes) for t in TERRAINS}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2) + "\n")
    for t, r in result.items():
        print(t, {m: (round(v["slowest_is_best"], 2), v["best_alpha_counts"]) for m, v in r.items()})


if __name__ == "__main__":
    main()
