# ruff: noqa: I001  (cart must be imported before mujoco)
"""The closed-loop headline: CART against nominal, conservative and both oracles on the test
courses of the four hard terrains. Writes benchmarks/results/closed_loop.json.

    python benchmarks/closed_loop.py ckpt=outputs/train/<closed_loop run>/model.pt [eval.trials=50] [KEY=VALUE ...]

Any key of conf/evaluate.yaml can be overridden. Trials go to benchmarks/results/closed_loop_run/
(or ``out=DIR``) and resume there: rerun the same command to continue. ``result=STEM`` writes
benchmarks/results/STEM.json instead (another model's table beside the headline).
"""

from __future__ import annotations

import cart  # noqa: F401  (first: selects MUJOCO_GL=egl before mujoco picks a GL backend)


from evaluation_bench import RESULTS, check_stem, evaluation_config, run, split_arg, split_out, write_result
from command_line import rerun_command

from cart.errors import ConfigError
from cart.eval.headline import headline_with_terrains
from cart.eval.evaluation import evaluate_rows

DEFAULTS = ["terrain=hard4", "eval.terrains=[rough,boxes,slope_up,slope_down]", "eval.difficulties=[0.7]",
            "eval.trials=50", "eval.split=test", "eval.methods=[nominal,conservative,cart,oracle,robust_oracle]"]


def main(argv: list[str]) -> dict:
    out, overrides = split_out(argv, RESULTS / "closed_loop_run")
    stem, overrides = split_arg(overrides, "result", "closed_loop")
    check_stem("result=", stem)
    cfg = evaluation_config([*DEFAULTS, *overrides])
    if not cfg.ckpt:
        raise ConfigError("ckpt: the closed_loop model is required (python train.py experiment=closed_loop)")
    rows, _ = evaluate_rows(cfg, out)
    result = {"command": rerun_command(__file__, argv), "run_dir": str(out),
              "trials_per_terrain": int(cfg.eval.trials), "difficulty": list(cfg.eval.difficulties),
              **headline_with_terrains(rows, n_boot=int(cfg.eval.bootstrap))}
    return write_result(stem, result)


if __name__ == "__main__":
    run(main)
