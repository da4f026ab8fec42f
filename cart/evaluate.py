"""``python -m cart.evaluate ckpt=PATH robot=anymal terrain=rough difficulty=0.8 eval.trials=20
eval.methods=[nominal,cart,oracle]``: closed-loop trials of each method on the same seeds
(disjoint from training) over the scenarios ``eval.terrains x eval.difficulties``, in
parallel processes and resumable; writes results.csv, summary.md and plots into the run
directory, and the JSON line it prints into result.json."""

from __future__ import annotations

import json
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

import cart.config.store  # noqa: F401  (registers the config schemas)
from cart.cli import run_cli
from cart.config.paths import CONF_DIR
from cart.config.run_record import record_run
from cart.config.validate import validate_world
from cart.errors import report_errors
from cart.eval.eval_config import validate_eval
from cart.eval.evaluation import evaluate
from cart.eval.jsonsafe import json_safe
from cart.eval.trial_store import check_directory


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="evaluate")
@report_errors
def main(cfg: DictConfig) -> None:
    out_dir = Path(HydraConfig.get().runtime.output_dir)
    validate_world(cfg)
    validate_eval(cfg)
    check_directory(cfg, out_dir)  # all before anything is written into the run directory
    record_run(cfg, out_dir)
    result = json_safe(evaluate(cfg, out_dir))
    (out_dir / "result.json").write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps(result))


if __name__ == "__main__":
    run_cli(main)
