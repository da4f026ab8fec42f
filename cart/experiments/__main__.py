"""``python -m cart.experiments NAME [overrides]``: the same as ``python -m cart.experiments.NAME``."""

from __future__ import annotations

import importlib
import sys

from cart.experiments import STUDIES


def main() -> None:
    if len(sys.argv) < 2 or sys.argv[1] not in STUDIES:
        given = repr(sys.argv[1]) if len(sys.argv) > 1 else "none"
        print(f"error: experiment name: unknown study {given}; allowed: {', '.join(STUDIES)}", file=sys.stderr)
        sys.exit(2)
    name = sys.argv.pop(1)
    importlib.import_module(f"cart.experiments.{name}").main()


if __name__ == "__main__":
    main()
