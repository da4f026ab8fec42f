"""Hydra's run records (``.hydra/config.yaml``, ``hydra.yaml``, ``overrides.yaml``) and the
software and CPU of the run (``software.json``), written only once a command's config has
been validated.

The entry points' configs set ``hydra.output_subdir: null``, so Hydra itself writes
nothing into a run directory before our checks run: a refused command leaves an existing
directory exactly as it was.
"""

from __future__ import annotations

import json
from pathlib import Path

from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from cart.provenance import software

SUBDIR = ".hydra"


def record_run(cfg: DictConfig, out_dir: Path) -> None:
    hydra_cfg = HydraConfig.get()
    target = Path(out_dir) / SUBDIR
    target.mkdir(parents=True, exist_ok=True)
    OmegaConf.save(cfg, target / "config.yaml")
    OmegaConf.save(OmegaConf.create({"hydra": hydra_cfg}), target / "hydra.yaml")
    OmegaConf.save(OmegaConf.create(list(hydra_cfg.overrides.task)), target / "overrides.yaml")
    (target / "software.json").write_text(json.dumps(software(), indent=2) + "\n")
