"""The paper's studies, one module each: ``python -m cart.experiments.NAME [overrides]``.

A study's config is ``conf/studies/NAME.yaml`` (the shared ``conf/study.yaml`` plus its own
settings under ``study``; ``experiment=paper`` on the command line adds the paper's scale
over them). A study is three steps, so each can be read, tested and replaced alone:
``validate`` (before anything is written), ``run`` (the measurements, in memory) and
``report`` (CSV, PNG and summary.md into the run directory, and the JSON line, also saved
as ``result.json``).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from omegaconf import DictConfig

STUDIES = ("dq_vibration", "blind_phase", "snow_grass", "success_vs_difficulty")
RESULT_FILE = "result.json"


@dataclass(frozen=True)
class Study:
    name: str
    validate: Callable[[DictConfig, Path], None]  # (cfg, run dir), before anything is written there
    run: Callable[[DictConfig, Path, bool], Any]  # (cfg, run dir for resumable work, progress) -> results
    report: Callable[[DictConfig, Any, Path], dict]  # (cfg, results, run dir) -> the JSON line


def execute(study: Study, cfg: DictConfig, out: Path, progress: bool = True) -> dict:
    """Run and report a validated ``study`` into ``out``; the JSON line (also in ``out/result.json``)."""
    from cart.eval.jsonsafe import json_safe

    result = json_safe(study.report(cfg, study.run(cfg, out, progress), out))
    (out / RESULT_FILE).write_text(json.dumps(result, indent=2) + "\n")
    return result


def run_study(study: Study) -> None:
    """Hydra entry point of ``study``: compose ``conf/studies/<name>.yaml``, validate it, then run."""
    import hydra
    from hydra.core.hydra_config import HydraConfig

    import cart.config.store  # noqa: F401  (registers the config schemas)
    from cart.cli import run_cli
    from cart.config.paths import CONF_DIR
    from cart.config.run_record import record_run
    from cart.config.validate import validate_labelling
    from cart.errors import report_errors
    from cart.logs import check_record

    @hydra.main(version_base="1.3", config_path=CONF_DIR, config_name=f"studies/{study.name}")
    @report_errors
    def main(cfg: DictConfig) -> None:
        out = Path(HydraConfig.get().runtime.output_dir)
        validate_labelling(cfg)
        check_record(str(cfg.record))
        study.validate(cfg, out)  # everything checked before the run directory gets its first file
        record_run(cfg, out)
        print(json.dumps(execute(study, cfg, out)))

    run_cli(main)
