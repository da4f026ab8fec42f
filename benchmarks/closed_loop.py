# ruff: noqa: I001  (cart must be imported before mujoco)
"""The closed-loop headline: CART against nominal, conservative and both oracles on the test
courses of the four hard terrains. Writes benchmarks/results/closed_loop.json.

    python benchmarks/closed_loop.py ckpt=outputs/train/<closed_loop run>/model.pt [eval.trials=50] [KEY=VALUE ...]

Any key of conf/evaluate.yaml can be overridden. Trials go to benchmarks/results/closed_loop_run/
(or ``out=DIR``) and resume there: rerun the same command to continue.
"""

from __future__ import annotations

import cart  # noqa: F401  (first: selects MUJOCO_GL=egl before mujoco picks a GL backend)

import json
import shlex
import sys
from pathlib import Path

from hydra import compose, initialize_config_dir

import cart.config.store  # noqa: F401
from cart.errors import ConfigError
from cart.eval.headline import headline_with_terrains
from cart.eval.jsonsafe import json_safe
from cart.evaluate import evaluate_rows

ROOT = Path(__file__).resolve().parents[1]
DEFAULTS = ["terrain=hard4", "eval.terrains=[rough,boxes,slope_up,slope_down]", "eval.difficulties=[0.7]",
            "eval.trials=50", "eval.split=test", "eval.methods=[nominal,conservative,cart,oracle,robust_oracle]"]


def main(argv: list[str]) -> dict:
    out = ROOT / "benchmarks" / "results" / "closed_loop_run"
    overrides = []
    for arg in argv:
        if arg.startswith("out="):
            out = Path(arg.split("=", 1)[1])
        else:
            overrides.append(arg)
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("evaluate", overrides=[*DEFAULTS, *overrides])
    if not cfg.ckpt:
        raise ConfigError("ckpt: the closed_loop model is required (python train.py experiment=closed_loop)")
    rows, _ = evaluate_rows(cfg, out)
    result = {"command": shlex.join(["python", "benchmarks/closed_loop.py", *argv]), "run_dir": str(out),
              "trials_per_terrain": int(cfg.eval.trials), "difficulty": list(cfg.eval.difficulties),
              **headline_with_terrains(rows, n_boot=int(cfg.eval.bootstrap))}
    path = ROOT / "benchmarks" / "results" / "closed_loop.json"
    path.write_text(json.dumps(json_safe(result), indent=2))
    return result


if __name__ == "__main__":
    try:
        print(json.dumps(json_safe(main(sys.argv[1:]))))
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        sys.exit(2)
