# ruff: noqa: I001  (cart must be imported before mujoco)
"""Labelling throughput: samples/s, branch physics steps/s vs raw mj_step, worker speed-up.

Side by side in one run on the same model and terrain:
  * raw single-thread ``mj_step`` steps/s, replaying the controls each branch applied
    from the same state (the same trajectories, without controller or cost),
  * physics steps/s inside branch rollouts (controller, cost and fall checks in the loop),
    their ratio under ``ratio``,
  * end-to-end labelled samples/s of ``cart.generate`` with 1 and with 2 workers
    (``samples_per_s`` is the 1-worker figure; ``worker_speedup`` = 2-worker / 1-worker),
  * the branch ratio and 1-worker samples/s again with the ONNX policy controller on the
    Go2 MJCF (``labelling_ratio_policy``, ``samples_per_s_policy``): one onnxruntime call
    with batch K per control tick.
Writes benchmarks/results/labelling_throughput.json.

    python benchmarks/labelling_throughput.py [--samples 48] [--decisions 4] [overrides ...]
"""

from __future__ import annotations

import cart  # noqa: F401  (first: selects MUJOCO_GL=egl before mujoco picks a GL backend)

import argparse
import json
import tempfile
import time
from pathlib import Path

import mujoco
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

import cart.config.store  # noqa: F401
from cart.data.collect import Episode, episode_seeds
from cart.data.generation import generate
from cart.tss import build_library

CONF = Path(__file__).resolve().parents[1] / "conf"
POLICY = ["robot=go2_mjcf", "controller=onnx_policy", "tss.dhs=[0.0]"]


class _Recording:
    """Stands in for the controller and records the controls it writes to each branch."""

    def __init__(self, controller) -> None:
        self.inner, self.controls = controller, []

    def get_state(self):
        return self.inner.get_state()

    def compute_batch(self, state, datas, commands):
        self.inner.compute_batch(state, datas, commands)
        self.controls.append([d.ctrl.copy() for d in datas])


def branch_ratio(cfg, decisions: int) -> dict:
    """Branch rollouts vs raw mj_step replaying the very same controls from the same state."""
    library = build_library(OmegaConf.to_object(cfg.tss))
    ep = Episode(cfg, library, episode_seeds(OmegaConf.to_object(cfg.data), 0, 0))
    ep.act(1.0, 0.0)
    m, d, brancher = ep.model, ep.data, ep.brancher
    dt = m.opt.timestep * ep.substeps
    branch_time = raw_time = 0.0
    steps = 0
    for _ in range(decisions):  # alternating, so machine noise hits both alike
        brancher.physics_steps = 0
        start = time.perf_counter()
        brancher.label(library)
        branch_time += time.perf_counter() - start
        steps += brancher.physics_steps
        recorder, ctl = _Recording(brancher.controller), brancher.controller
        brancher.controller = recorder
        brancher.label(library)  # the same trajectories again, recording their controls
        brancher.controller = ctl
        ticks = [round((b.time - d.time) / dt) for b in brancher._pool[:library.size]]
        replay = mujoco.MjData(m)
        for i, n in enumerate(ticks):
            mujoco.mj_copyData(replay, m, d)
            start = time.perf_counter()
            for tick in recorder.controls[:n]:
                replay.ctrl[:] = tick[i]
                mujoco.mj_step(m, replay, ep.substeps)
            raw_time += time.perf_counter() - start
        ep.act(1.0, 0.0)
    ep.task.close()
    branch, raw = steps / branch_time, steps / raw_time
    return {"num_candidates": library.size, "branch_steps_per_s": branch, "raw_steps_per_s": raw,
            "ratio": branch / raw}


def samples_per_s(cfg, samples: int, workers: int) -> float:
    with tempfile.TemporaryDirectory() as root:
        # The same shards for both worker counts: 8 of them, so two workers stay busy.
        run = OmegaConf.merge(cfg, {"data": {"root": root, "workers": workers, "num_samples": samples,
                                             "shard_size": max(1, samples // 8)}})
        start = time.perf_counter()
        generate(run, progress=False)
        return samples / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=48)
    parser.add_argument("--decisions", type=int, default=4)
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results" / "labelling_throughput.json")
    parser.add_argument("overrides", nargs="*", help="Hydra overrides of conf/generate.yaml")
    args = parser.parse_args()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("generate", overrides=args.overrides)
        policy_cfg = compose("generate", overrides=[*args.overrides, *POLICY])
    result = {"robot": cfg.robot.name, "terrain": cfg.terrain.name, "overrides": args.overrides}
    result.update(branch_ratio(cfg, args.decisions))
    one = samples_per_s(cfg, args.samples, 1)
    two = samples_per_s(cfg, args.samples, 2)
    result.update({"samples_per_s": one, "samples_per_s_2_workers": two, "worker_speedup": two / one})
    policy = branch_ratio(policy_cfg, args.decisions)
    result.update({"policy_overrides": POLICY, "policy_num_candidates": policy["num_candidates"],
                   "policy_branch_steps_per_s": policy["branch_steps_per_s"],
                   "policy_raw_steps_per_s": policy["raw_steps_per_s"], "labelling_ratio_policy": policy["ratio"],
                   "samples_per_s_policy": samples_per_s(policy_cfg, args.samples, 1), "mujoco": mujoco.__version__})
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps(result))


if __name__ == "__main__":
    main()
