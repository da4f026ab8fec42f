# ruff: noqa: I001  (cart must be imported before mujoco)
"""Does the nominal command cross stairs and the mixed course? Blind trot vs terrain-aware trot.

ANYmal walks the nominal command (alpha 1, dh 0, 0.6 m/s, up to 40 s) over ``--seeds``
course seeds of each scenario, once with ``controller=trot`` (blind: ground plane fitted to
touchdowns) and once with ``controller=trot_terrain`` (footholds off step edges, foot
heights and swing clearance from the height raster). A trial crosses when it reaches the
goal without a fall. Writes benchmarks/results/stairs_crossing.json.

    python benchmarks/stairs_crossing.py [--seeds 10] [--workers 2]
"""

from __future__ import annotations

import cart  # noqa: F401  (first: selects MUJOCO_GL=egl before mujoco picks a GL backend)

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from hydra import compose, initialize_config_dir
from tqdm import tqdm
from command_line import rerun_command

import cart.config.store  # noqa: F401
from cart.config.paths import CONF_DIR
from cart.sim.fixed_walk import walk

SCENARIOS = [("stairs", 0.3), ("stairs", 0.5), ("mixed", 0.35)]
CONTROLLERS = ["trot", "trot_terrain"]
OUT = Path(__file__).parent / "results" / "stairs_crossing.json"


def _walk(job: tuple[str, str, float, int]) -> dict:
    controller, terrain, difficulty, seed = job
    with initialize_config_dir(CONF_DIR, version_base="1.3"):
        cfg = compose("walk", overrides=[f"controller={controller}", f"terrain={terrain}", f"difficulty={difficulty}",
                                         "speed=0.6", "duration=40", f"seed={seed}"])
    m = walk(cfg)
    return {"success": bool(m["success"]), "fell": bool(m["fell"]), "distance": round(float(m["distance"]), 2)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    jobs = [(c, t, d, s) for c in CONTROLLERS for t, d in SCENARIOS for s in range(args.seeds)]
    with ProcessPoolExecutor(args.workers) as pool:
        results = list(tqdm(pool.map(_walk, jobs), total=len(jobs), desc="walks", unit="walk"))
    rows: dict[str, dict] = {}
    for (c, t, d, _), r in zip(jobs, results, strict=True):
        row = rows.setdefault(f"{c}/{t}/{d}", {"controller": c, "terrain": t, "difficulty": d, "trials": []})
        row["trials"].append(r)
    for row in rows.values():
        row["crossed"] = sum(r["success"] for r in row["trials"])
        row["fell"] = sum(r["fell"] for r in row["trials"])
        row["seeds"] = len(row["trials"])
    out = {"command": rerun_command(__file__, sys.argv[1:]),
           "robot": "anymal", "command_alpha_dh": [1.0, 0.0], "speed": 0.6, "scenarios": list(rows.values())}
    OUT.write_text(json.dumps(out, indent=1) + "\n")
    for row in rows.values():
        name = f"{row['controller']:>13} {row['terrain']:>7} d={row['difficulty']}"
        print(f"{name}: crossed {row['crossed']}/{row['seeds']}")


if __name__ == "__main__":
    main()
