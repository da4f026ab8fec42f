"""The shell command that regenerates a benchmark's result file, stored as its ``command`` key."""

from __future__ import annotations

import shlex
from collections.abc import Sequence
from pathlib import Path


def rerun_command(script: str, argv: Sequence[str]) -> str:
    """``python benchmarks/<script's name> ARGS``, quoted for a shell: an override's brackets, braces
    and commas (``eval.terrains=[a,b]``, ``eval.look_commands={grass:[1.0,0.0]}``) are kept as typed."""
    return shlex.join(["python", f"benchmarks/{Path(script).name}", *argv])
