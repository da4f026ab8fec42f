# ruff: noqa: I001  (cart must be imported before mujoco)
"""What look-ahead over the library can reach: nominal, the exact oracle and the robust
oracle at several sensor-noise levels, per terrain, on the validation courses (no choice
made on test). Writes benchmarks/results/reachability.json.

    python benchmarks/reachability.py [--scales 1,3] [KEY=VALUE ...]   # e.g. eval.trials=10

Trials go to benchmarks/results/reachability_run/ (or out=DIR) and resume there: one
directory holds every scale (the robust oracle's trials are keyed by their noise).
"""

from __future__ import annotations

import cart  # noqa: F401  (first: selects MUJOCO_GL=egl before mujoco picks a GL backend)

import argparse

from evaluation_bench import RESULTS, evaluation_config, run, split_out, write_result
from command_line import rerun_command

from cart.eval.statistics import method_summary
from cart.eval.runner import run_trials

DEFAULTS = ["terrain=hard4", "eval.terrains=[rough,boxes]", "eval.difficulties=[0.7]", "eval.trials=10",
            "eval.split=validation"]


def per_terrain(rows: list[dict]) -> dict:
    out = {}
    for terrain in dict.fromkeys(r["terrain"] for r in rows):
        s = method_summary([r for r in rows if r["terrain"] == terrain], n_boot=1)
        out[terrain] = {m: {k: v[k] for k in ("trials", "success_rate", "cost", "angular_rate_var")}
                        for m, v in s.items()}
    return out


def main(argv: list[str]) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scales", type=lambda v: [float(x) for x in v.split(",")], default=[1.0],
                        help="noise scales, comma-separated (eval.noise.scale)")
    args, overrides = parser.parse_known_args(argv)
    out, keep = split_out(overrides, RESULTS / "reachability_run")
    result = {"command": rerun_command(__file__, argv), "run_dir": str(out),
              "scales": {}}
    for i, scale in enumerate(args.scales):
        methods = "[nominal,oracle,robust_oracle]" if i == 0 else "[robust_oracle]"
        cfg = evaluation_config([*DEFAULTS, *keep, f"eval.methods={methods}", f"eval.noise.scale={scale}"])
        rows = run_trials(cfg, out)
        result["scales"][f"{scale:g}"] = {"noise": {k: float(cfg.eval.noise[k]) * scale for k in
                                                    ("joint_vel", "base_rate", "base_vel", "height")},
                                          "copies": int(cfg.eval.noise.copies), "per_terrain": per_terrain(rows)}
    return write_result("reachability", result)


if __name__ == "__main__":
    run(main)
