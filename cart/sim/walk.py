"""Walk demo: ``python -m cart.sim.walk robot=anymal terrain=rough difficulty=0.3 duration=20
speed=0.6 alpha=1.0 dh=0.0 seed=0 [video=true]`` walks with a fixed (alpha, dh) command
through the composer traversal task and prints one JSON line of episode metrics."""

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
from cart.errors import report_errors
from cart.sim.fixed_walk import validate_walk, walk


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="walk")
@report_errors
def main(cfg: DictConfig) -> None:
    out_dir = Path(HydraConfig.get().runtime.output_dir)
    validate_walk(cfg)
    record_run(cfg, out_dir)
    metrics = walk(cfg, out_dir)
    keys = ("fell", "success", "time", "distance", "roll_var", "pitch_var", "yaw_var", "roll_rate_var",
            "pitch_rate_var", "yaw_rate_var", "angular_rate_var", "slip", "tracking_error", "effort", "video",
            "recording")
    print(json.dumps({k: metrics[k] for k in keys if k in metrics}))


if __name__ == "__main__":
    run_cli(main)
