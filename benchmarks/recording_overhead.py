# ruff: noqa: I001  (cart must be imported before mujoco)
"""Recording overhead per trial and the render cost of a readable video frame.

Side by side in one run, the same trials (same courses, same policy) interleaved:
  * wall time per closed-loop trial with ``record`` none, mcap and rerun
    (``overhead_mcap`` / ``overhead_rerun``: recorded / unrecorded - 1; goal <= 0.15), for
    a CART policy (the model of conf/model/cart.yaml, initial weights: timing does not
    depend on them), whose camera renders at every decision anyway, so the recording
    reuses the image; and for the nominal command (``*_nominal``), which renders only
    for the recording, the dearer case;
  * the chase camera's render time per frame, plain (flat light) and readable (key light
    with shadows, ground grid, caption): ``frame_ms_plain``, ``frame_ms_readable``.
Writes benchmarks/results/recording_overhead.json.

    python benchmarks/recording_overhead.py [--trials 3] [--decisions 12] [overrides ...]
"""

from __future__ import annotations

import cart  # noqa: F401  (first: selects MUJOCO_GL=egl before mujoco picks a GL backend)

import argparse
import json
import tempfile
import time
from pathlib import Path

import mujoco
import numpy as np
import torch
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

import cart.config.store  # noqa: F401
from cart.eval.closed_loop import run_trial
from cart.eval.eval_config import course_seeds
from cart.eval.policies import CartPolicy, FixedCommand
from cart.modules.build import build_model
from cart.sim.setup import world_from_config
from cart.sim.video import FollowVideo
from cart.sim.world import place_robot
from cart.tss import build_library

CONF = Path(__file__).resolve().parents[1] / "conf"
OUT = Path(__file__).resolve().parent / "results" / "recording_overhead.json"


def trial_times(cfg, policy, trials: int, decisions: int, tmp: Path) -> dict[str, list[float]]:
    library = build_library(OmegaConf.to_object(cfg.tss))
    times: dict[str, list[float]] = {"none": [], "mcap": [], "rerun": []}
    suffix = {"mcap": ".mcap", "rerun": ".rrd"}
    run_trial(cfg, library, policy, course_seeds(99, 0.3), 1)  # warm imports and GL
    run_trial(cfg, library, policy, course_seeds(99, 0.3), 1, record_to=tmp / "warm.rrd")
    for i in range(trials):
        for kind in times:  # interleaved, so drifts of a shared machine fall on every kind alike
            path = None if kind == "none" else tmp / f"{policy.name}-{kind}{i}{suffix[kind]}"
            start = time.perf_counter()
            run_trial(cfg, library, policy, course_seeds(i, 0.3), decisions, record_to=path)
            times[kind].append(time.perf_counter() - start)
    return times


def frame_times(cfg, frames: int) -> dict[str, float]:
    world = world_from_config(cfg)
    physics, layout = world.compile()
    m, d = physics.model.ptr, physics.data.ptr
    place_robot(m, d, layout, world.course, np.tile([0.0, 0.7, -1.4], 4), world.robot.h0, x=world.course.start_x + 3)
    mujoco.mj_forward(m, d)
    out = {}
    for name, video in (("plain", FollowVideo(m, layout, readable=False)),
                        ("readable", FollowVideo(m, layout, course=world.course))):
        video.render(d, "warm-up")
        start = time.perf_counter()
        for _ in range(frames):
            video.render(d, "alpha 1.00  dh +0.000")
        out[name] = 1000 * (time.perf_counter() - start) / frames
        video.close()
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=3)
    parser.add_argument("--decisions", type=int, default=12)
    parser.add_argument("--frames", type=int, default=20)
    parser.add_argument("overrides", nargs="*")
    args = parser.parse_args()
    overrides = ["terrain=rough", *args.overrides]
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config_name="evaluate", overrides=overrides)
        walk_cfg = compose(config_name="walk", overrides=["terrain=boxes", "difficulty=0.3"])
    torch.set_num_threads(1)  # as in an evaluation worker
    cart_policy = CartPolicy(build_model(cfg, build_library(OmegaConf.to_object(cfg.tss))))
    with tempfile.TemporaryDirectory() as tmp:
        times = trial_times(cfg, cart_policy, args.trials, args.decisions, Path(tmp))
        nominal = trial_times(cfg, FixedCommand("nominal", 1.0, 0.0), args.trials, args.decisions, Path(tmp))
        sizes = {k: sum(p.stat().st_size for p in Path(tmp).glob(f"cart-{k}*")) / args.trials
                 for k in ("mcap", "rerun")}
    frames = frame_times(walk_cfg, args.frames)
    median = {k: float(np.median(v)) for k, v in times.items()}
    median_nominal = {k: float(np.median(v)) for k, v in nominal.items()}
    result = {
        "command": "python benchmarks/recording_overhead.py " + " ".join(
            [f"--trials {args.trials}", f"--decisions {args.decisions}", f"--frames {args.frames}", *args.overrides]),
        "overrides": overrides, "decisions_per_trial": args.decisions, "trials": args.trials,
        "trial_s": {k: [round(t, 3) for t in v] for k, v in times.items()},
        "trial_s_median": median,
        "overhead_mcap": median["mcap"] / median["none"] - 1, "overhead_rerun": median["rerun"] / median["none"] - 1,
        "trial_s_median_nominal": median_nominal,
        "overhead_mcap_nominal": median_nominal["mcap"] / median_nominal["none"] - 1,
        "overhead_rerun_nominal": median_nominal["rerun"] / median_nominal["none"] - 1,
        "goal_overhead": 0.15, "file_bytes_per_trial": sizes,
        "frame_ms_plain": frames["plain"], "frame_ms_readable": frames["readable"],
        "frame_cost_ratio": frames["readable"] / frames["plain"],
    }
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps(result))


if __name__ == "__main__":
    main()
