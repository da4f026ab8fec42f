# ruff: noqa: I001  (cart must be imported before mujoco)
"""Which constant command crosses each surface? Every constant (alpha, dh) of the TSS library,
held for a whole walk, over courses made of one surface only.

For the paradox surfaces the study's expected-cost table reads from the oracle's labels (0.8 s
branches from the oracle's own states); this is the closed-loop check beside it: ANYmal walks
``--seeds`` course seeds (4005000+, disjoint from every other seed set) of each scenario, a
course whose six tiles are all one look/feel surface, at difficulty 0.3 for up to 40 s, once per
constant command. A walk crosses when it reaches the goal without a fall. Per scenario, the best
command crosses most often (then slips least). Writes benchmarks/results/constant_commands.json.

    python benchmarks/constant_commands.py [--seeds 6] [--workers 2]

Other worlds, for a file of their own (``--out STEM``: benchmarks/results/STEM.json): ``--set
KEY=VALUE`` (repeatable) overrides the walk's config (robot, controller, surface parameters),
``--tss KEY=VALUE`` the library's, ``--scenarios course:look/feel,...`` picks the surfaces, e.g.
over the learned Go2 policy (docs/paradox_go2.md):

    python benchmarks/constant_commands.py --out constant_commands_go2 --speed 0.5 --duration 60 \
        --set robot=go2_mjcf --set controller=onnx_policy --tss "tss.dhs=[0.0]" \
        --scenarios grass_ice:grass/grass,grass_ice:grass/ice,grass_rubble:grass/rubble
"""

from __future__ import annotations

import cart  # noqa: F401  (first: selects MUJOCO_GL=egl before mujoco picks a GL backend)

import argparse
import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from tqdm import tqdm

from evaluation_bench import check_stem, write_result
from command_line import rerun_command

import cart.config.store  # noqa: F401
from cart.config.paths import CONF_DIR
from cart.errors import ConfigError
from cart.eval.paradox import constant_commands
from cart.sim.fixed_walk import walk
from cart.tss import build_library

# (course whose ground and tile lengths the walk keeps, look, feel)
SCENARIOS = [("grass_rubble", "grass", "grass"), ("grass_rubble", "grass", "rubble"),
             ("grass_ice", "grass", "grass"), ("grass_ice", "grass", "ice")]
SEED_OFFSET = 4005000
OUT = "constant_commands"  # benchmarks/results/OUT.json unless --out says


def _config(terrain: str, look: str, feel: str, alpha: float, dh: float, seed: int, world: tuple[str, ...]):
    with initialize_config_dir(CONF_DIR, version_base="1.3"):
        return compose("walk", overrides=[f"terrain={terrain}", f"terrain.surfaces=[{{visual:{look},physical:{feel}}}]",
                                          "difficulty=0.3", f"seed={seed}", f"alpha={alpha}", f"dh={dh}", *world])


def _scenarios(text: str) -> list[tuple[str, str, str]]:
    """"course:look/feel,..." -> [(course, look, feel)]; a malformed entry is one line naming it."""
    out = []
    for item in text.split(","):
        course, _, surface = item.partition(":")
        look, _, feel = surface.partition("/")
        if not (course and look and feel):
            raise SystemExit(f"error: --scenarios: {item!r} is not course:look/feel (e.g. grass_ice:grass/ice)")
        out.append((course, look, feel))
    return out


def _walk(job: tuple) -> dict:
    m = walk(_config(*job))
    return {"success": bool(m["success"]), "fell": bool(m["fell"]), "time": float(m["time"]),
            "slip_per_s": float(m["slip"]) / max(float(m["time"]), 1e-9),
            "angular_rate_var": float(m["angular_rate_var"])}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=6)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--speed", type=float, default=0.6, help="reference speed (m/s)")
    parser.add_argument("--duration", type=float, default=40.0, help="walk length limit (s)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="walk config override")
    parser.add_argument("--tss", action="append", default=[], metavar="KEY=VALUE", help="library override")
    parser.add_argument("--scenarios", type=_scenarios, default=SCENARIOS, help="course:look/feel,...")
    parser.add_argument("--out", default=OUT, help="benchmarks/results/OUT.json")
    args = parser.parse_args()
    try:
        check_stem("--out ", args.out)
    except ConfigError as err:
        raise SystemExit(f"error: {err}") from None
    world = (f"speed={args.speed}", f"duration={args.duration}", *args.set)
    with initialize_config_dir(CONF_DIR, version_base="1.3"):
        library = build_library(OmegaConf.to_object(compose("train", overrides=args.tss).tss))
    commands = sorted(constant_commands(library.sequences))
    nominal = min(commands, key=lambda c: (abs(c[0] - 1.0), abs(c[1])))  # (1.0, 0.0) in every library that has it
    jobs = [(t, look, feel, a, d, SEED_OFFSET + s, world) for t, look, feel in args.scenarios for a, d in commands
            for s in range(args.seeds)]
    with ProcessPoolExecutor(args.workers) as pool:
        results = list(tqdm(pool.map(_walk, jobs), total=len(jobs), desc="walks", unit="walk"))
    rows: dict[str, dict] = {}
    for (t, look, feel, a, d, _, _), r in zip(jobs, results, strict=True):
        row = rows.setdefault(f"{t}:{look}/{feel}", {"course": t, "surface": f"{look}/{feel}", "commands": {}})
        row["commands"].setdefault(f"{a:.2f},{d:+.2f}", []).append(r)
    for row in rows.values():
        table = {}
        for key, trials in row["commands"].items():
            table[key] = {"crossed": sum(r["success"] for r in trials), "fell": sum(r["fell"] for r in trials),
                          "seeds": len(trials), "slip_per_s": float(np.mean([r["slip_per_s"] for r in trials])),
                          "angular_rate_var": float(np.mean([r["angular_rate_var"] for r in trials]))}
        row["commands"] = table
        row["best"] = min(table, key=lambda k: (-table[k]["crossed"], table[k]["slip_per_s"]))
    robot = next((a.split("=", 1)[1] for a in args.set if a.startswith("robot=")), "anymal")
    out = {"command": rerun_command(__file__, sys.argv[1:]), "robot": robot,
           "difficulty": 0.3, "speed": args.speed, "duration_s": args.duration, "seed_offset": SEED_OFFSET,
           "overrides": list(args.set), "scenarios": list(rows.values())}
    write_result(args.out, out)
    key = f"{nominal[0]:.2f},{nominal[1]:+.2f}"
    for row in rows.values():
        best, nominal_row = row["commands"][row["best"]], row["commands"][key]
        print(f"{row['course']:>12} {row['surface']:>12}: best ({row['best']}) crossed "
              f"{best['crossed']}/{best['seeds']}; nominal {nominal_row['crossed']}/{nominal_row['seeds']}")


if __name__ == "__main__":
    main()
