"""``python -m cart.generate robot=anymal terrain=rough data.num_samples=N data.workers=W data.root=DIR``

Generates (or completes) a labelled-rollout dataset and prints one JSON line:
``{"dir": ..., "samples": ..., "manifest_sha256": ...}``. On a cluster, run shards as
Hydra multirun jobs: ``-m hydra/launcher=submitit_slurm data.num_jobs=8 data.job='range(8)'``.
"""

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
from cart.data.generation import generate, validate_data
from cart.errors import report_errors


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="generate")
@report_errors
def main(cfg: DictConfig) -> None:
    validate_data(cfg)
    record_run(cfg, Path(HydraConfig.get().runtime.output_dir))
    print(json.dumps(generate(cfg)), flush=True)


if __name__ == "__main__":
    run_cli(main)
