"""The paper's studies, one module each: ``python -m cart.experiments.NAME [overrides]``.

Each composes ``conf/study.yaml`` with ``experiment=NAME`` (``experiment=paper`` on the
command line is added on top, giving the paper's scale), writes CSV, PNG and a markdown
summary into its run directory, and prints one JSON line.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from pathlib import Path

from omegaconf import DictConfig

STUDIES = ("dq_vibration", "blind_phase", "snow_grass", "success_vs_difficulty")


def _select_experiment(name: str, argv: list[str]) -> list[str]:
    """argv with ``experiment=[name, ...]``: the study's config first, then any the user named."""
    out, extra = [], []
    for arg in argv:
        if arg.startswith("experiment="):
            value = arg.split("=", 1)[1].strip("[]")
            extra += [v for v in value.split(",") if v and v != name]
        else:
            out.append(arg)
    return out + [f"experiment=[{','.join([name, *extra])}]"]


def run_study(name: str, body: Callable[[DictConfig, Path], dict]) -> None:
    """Hydra entry point for study ``name``: compose, run ``body(cfg, run_dir)``, print its JSON line."""
    import hydra
    from hydra.core.hydra_config import HydraConfig

    import cart.config.store  # noqa: F401  (registers the config schemas)
    from cart.cli import run_cli
    from cart.config.groups import group_options
    from cart.config.paths import CONF_DIR
    from cart.config.run_record import record_run
    from cart.config.validate import validate_labelling
    from cart.errors import report_errors
    from cart.eval.jsonsafe import json_safe

    selected = _select_experiment(name, sys.argv[1:])
    chosen = selected[-1].split("=", 1)[1].strip("[]").split(",")
    unknown = [c for c in chosen if c not in group_options("experiment")]
    if unknown:
        print(f"error: experiment: unknown {unknown[0]!r}; allowed: {', '.join(group_options('experiment'))}",
              file=sys.stderr)
        sys.exit(2)
    # the job (and its run directory, outputs/experiments/<name>/...) is named after the study
    sys.argv = [sys.argv[0], f"hydra.job.name={name}", *selected]

    @hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="study")
    @report_errors
    def main(cfg: DictConfig) -> None:
        out = Path(HydraConfig.get().runtime.output_dir)
        validate_labelling(cfg)
        record_run(cfg, out)
        print(json.dumps(json_safe(body(cfg, out))))

    run_cli(main)
