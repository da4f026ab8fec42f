"""``python -m cart.ensemble out=PATH.json members=A.pt,B.pt[,...]``: one model from several
trained ones (cart.modules.ensemble), usable wherever a model.pt is (``ckpt=PATH.json``).

The file holds each member's path (relative to it) and sha256, checked on every load, and the
selection rule benchmarks/selection_rule.py stores in it (``store=true``) as in a model.pt's card.
"""

from __future__ import annotations

import json
import sys

from cart.errors import ConfigError, report_errors
from cart.modules.model_io import write_ensemble

USAGE = "usage: python -m cart.ensemble out=PATH.json members=A.pt,B.pt[,...]"


def parse(argv: list[str]) -> tuple[str, list[str]]:
    args = {}
    for arg in argv:
        key, sep, value = arg.partition("=")
        if not sep or key not in ("out", "members"):
            raise ConfigError(f"{arg}: unknown argument; {USAGE}")
        args[key] = value
    if not args.get("out") or not args.get("members"):
        raise ConfigError(f"out= and members= are both required; {USAGE}")
    return args["out"], [m for m in args["members"].split(",") if m]


@report_errors
def main(argv: list[str]) -> None:
    out, members = parse(argv)
    blob = write_ensemble(out, members)
    print(json.dumps({"ensemble": out, "members": [m["path"] for m in blob["members"]]}))


if __name__ == "__main__":
    main(sys.argv[1:])
