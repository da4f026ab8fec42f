"""Files named in configs: a filesystem path, or ``pkg://package/relative/path`` inside an
installed package, found with ``importlib.util.find_spec`` (never by importing the package:
some packages' ``__init__`` pulls in a large stack)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

from cart.errors import ConfigError


def resolve_file(path: str, key: str, install_hint: str) -> Path:
    """The file ``path`` names; a missing package or file is a one-line ConfigError naming ``key``."""
    if path.startswith("pkg://"):
        package, _, rel = path[len("pkg://"):].partition("/")
        spec = importlib.util.find_spec(package)
        if spec is None or not spec.submodule_search_locations:
            raise ConfigError(f"{key}: package {package!r} is not installed ({install_hint})")
        resolved = Path(next(iter(spec.submodule_search_locations))) / rel
    else:
        resolved = Path(path).expanduser()
    if not resolved.is_file():
        raise ConfigError(f"{key}: file not found: {resolved}")
    return resolved
