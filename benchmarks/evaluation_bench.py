"""What the evaluation-based benchmarks share: composing the evaluation config, writing the
result file, and running as a command whose bad input is one line (exit status 2)."""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from pathlib import Path

from hydra import compose, initialize_config_dir
from omegaconf import DictConfig

import cart.config.store  # noqa: F401
from cart.errors import ConfigError
from cart.eval.jsonsafe import json_safe
from cart.provenance import software

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"


def evaluation_config(overrides: list[str]) -> DictConfig:
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return compose("evaluate", overrides=overrides)


def split_arg(argv: list[str], key: str, default: str) -> tuple[str, list[str]]:
    """The benchmark's own ``key=VALUE`` (the last one given, else ``default``) and the remaining arguments."""
    value, rest = default, []
    for arg in argv:
        if arg.startswith(f"{key}="):
            value = arg.split("=", 1)[1]
        else:
            rest.append(arg)
    return value, rest


def split_out(argv: list[str], default: Path) -> tuple[Path, list[str]]:
    """``out=DIR`` (the resumable trial directory) and the remaining arguments."""
    out, rest = split_arg(argv, "out", str(default))
    return Path(out), rest


def number_list(option: str, text: str) -> list[float]:
    """``option=1,2,3`` as numbers, or one line naming the option."""
    try:
        values = [float(x) for x in text.split(",") if x]
    except ValueError:
        raise ConfigError(f"{option}={text}: a comma-separated list of numbers, e.g. 0,0.02,0.05") from None
    if not values:
        raise ConfigError(f"{option}=: give at least one value")
    return values


def check_stem(option: str, stem: str) -> str:
    """``stem`` if it names a file in benchmarks/results/ (checked before the work, not after it)."""
    if not stem or "/" in stem:
        raise ConfigError(f"{option}{stem!r}: a file stem (benchmarks/results/STEM.json), no '/'")
    return stem


def write_result(name: str, result: dict) -> dict:
    """benchmarks/results/<name>.json, with the software and CPU it was measured with."""
    result = {**result, "software": software()}
    (RESULTS / f"{name}.json").write_text(json.dumps(json_safe(result), indent=2))
    return result


def run(main: Callable[[list[str]], dict]) -> None:
    try:
        print(json.dumps(json_safe(main(sys.argv[1:]))))
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        sys.exit(2)
