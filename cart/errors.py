"""Errors a user can act on, and the one-line report that command-line entry points give."""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable
from typing import Any


class ConfigError(ValueError):
    """A bad config value, file or name; the message names the key or file and what is allowed."""


def report_errors(fn: Callable[..., Any]) -> Callable[..., Any]:
    """Turn a :class:`ConfigError` into one line on stderr and exit status 2, no traceback."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return fn(*args, **kwargs)
        except ConfigError as err:
            print(f"error: {err}", file=sys.stderr)
            sys.exit(2)

    return wrapper
