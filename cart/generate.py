"""``python -m cart.generate robot=anymal terrain=rough data.num_samples=N data.workers=W data.root=DIR``

Generates (or completes) a labelled-rollout dataset and prints one JSON line:
``{"dir": ..., "samples": ..., "manifest_sha256": ...}``. On a cluster, run shards as
Hydra multirun jobs: ``-m hydra/launcher=submitit_slurm data.num_jobs=8 data.job='range(8)'``.
"""

from __future__ import annotations

import json

import hydra
from omegaconf import DictConfig

import cart.config.store  # noqa: F401  (registers the config schemas)
from cart.config.paths import CONF_DIR
from cart.data.generation import generate
from cart.errors import report_errors


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="generate")
@report_errors
def main(cfg: DictConfig) -> None:
    print(json.dumps(generate(cfg)), flush=True)


if __name__ == "__main__":
    main()
