"""Running a Hydra entry point so that a config Hydra cannot compose is one line, exit 2.

Hydra reports a composition error (a value of the wrong type for a typed key, a key the
config does not have, an unknown group option) over several lines with exit status 1;
our own checks (:class:`cart.errors.ConfigError`) already give one line and status 2.
This makes both the same.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable

from hydra.errors import HydraException
from omegaconf.errors import OmegaConfBaseException

_NOISE = ("Set the environment variable", "object_type=", "To append to your config", "Traceback")


def one_line(err: BaseException) -> str:
    """The key (``full_key``) and the first meaningful sentence of Hydra's / OmegaConf's message."""
    lines = [line.strip() for line in str(err).splitlines() if line.strip()]
    key = next((line.split(":", 1)[1].strip() for line in lines if line.startswith("full_key:")), "")
    text = [line for line in lines if not line.startswith("full_key:") and not line.startswith(_NOISE)]
    cause = err.__cause__
    if cause is not None and str(cause).strip() and str(cause).splitlines()[0] not in " ".join(text):
        text.append(str(cause).splitlines()[0].strip())
    message = (" ".join(text) or type(err).__name__).split(" Config search path:")[0]
    return f"{key}: {message}" if key and not message.startswith(key) else message


def run_cli(main: Callable[[], object]) -> None:
    """Call a ``@hydra.main`` function; composition errors become ``error: <one line>``, exit 2."""
    os.environ.setdefault("HYDRA_FULL_ERROR", "1")  # let Hydra raise, so the error is reported here
    try:
        main()
    except (HydraException, OmegaConfBaseException) as err:
        print(f"error: {one_line(err)}", file=sys.stderr)
        sys.exit(2)
