# ruff: noqa: I001  (cart must be imported before mujoco)
"""Physics throughput with and without the low-level controller in the loop.

Measures, side by side in one run on the same model and terrain: raw ``mj_step`` steps/s
(controls frozen), and physics steps/s when the trot controller computes new controls
every 10 steps; then the same for the ONNX policy controller on its robot (Go2 MJCF,
``controller=onnx_policy``). Writes benchmarks/results/sim_throughput.json; ``ratio`` is
controller-in-the-loop / raw for the trot (1.0 would mean the controller costs nothing),
``ratio_policy`` the same for the policy (raw physics of its own robot).

    python benchmarks/sim_throughput.py [--robot anymal] [--terrain rough] [--seconds 10] [--repeats 3]
"""

from __future__ import annotations

import cart  # noqa: F401  (first: selects MUJOCO_GL=egl before mujoco picks a GL backend)

import argparse
import json
import platform
import time
from pathlib import Path

import mujoco
from hydra import compose, initialize_config_dir

import cart.config.store  # noqa: F401
from cart.sim.control.base import BaseCommand
from cart.sim.setup import controller_factory, world_from_config
from cart.sim.world import place_robot

CONF = Path(__file__).resolve().parents[1] / "conf"


POLICY = ["robot=go2_mjcf", "controller=onnx_policy"]


def measure(overrides: list[str], seconds: float, repeats: int) -> dict:
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("walk", overrides=overrides)
    world = world_from_config(cfg)
    physics, layout = world.compile()
    m, d = physics.model.ptr, physics.data.ptr
    controller = controller_factory(cfg, world.robot)(layout)
    substeps = int(cfg.physics.control_substeps)
    ticks = int(seconds / (m.opt.timestep * substeps))
    command = BaseCommand(vx=0.6, body_height=world.robot.h0)

    def reset() -> None:
        place_robot(m, d, layout, world.course, controller.standing_pose(world.robot.h0), world.robot.h0 + 0.01)
        controller.reset(m, d)

    def run_raw() -> float:
        reset()
        start = time.perf_counter()
        for _ in range(ticks):
            mujoco.mj_step(m, d, substeps)
        return ticks * substeps / (time.perf_counter() - start)

    def run_controlled() -> float:
        reset()
        start = time.perf_counter()
        for _ in range(ticks):
            controller.compute(d, command)
            mujoco.mj_step(m, d, substeps)
        return ticks * substeps / (time.perf_counter() - start)

    raw, ctl = [], []
    for _ in range(repeats):  # interleaved, so machine noise hits both alike
        raw.append(run_raw())
        ctl.append(run_controlled())
    best_raw, best_ctl = max(raw), max(ctl)
    return {"raw_steps_per_s": best_raw, "controller_steps_per_s": best_ctl, "ratio": best_ctl / best_raw,
            "controller_us_per_tick": (substeps / best_ctl - substeps / best_raw) * 1e6}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="anymal")
    parser.add_argument("--terrain", default="rough")
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results" / "sim_throughput.json")
    args = parser.parse_args()
    result = {"robot": args.robot, "terrain": args.terrain, "simulated_seconds": args.seconds, "repeats": args.repeats}
    result.update(measure([f"robot={args.robot}", f"terrain={args.terrain}"], args.seconds, args.repeats))
    policy = measure([*POLICY, f"terrain={args.terrain}"], args.seconds, args.repeats)
    result.update({"policy_overrides": POLICY, **{f"policy_{k}": v for k, v in policy.items() if k != "ratio"},
                   "ratio_policy": policy["ratio"], "mujoco": mujoco.__version__,
                   "python": platform.python_version(), "machine": platform.machine()})
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps(result))


if __name__ == "__main__":
    main()
