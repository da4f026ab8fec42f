"""Trial rows as CSV, the one writer every evaluation and study uses."""

from __future__ import annotations

import csv
from pathlib import Path


def write_csv(path: Path, rows: list[dict]) -> None:
    """Rows as CSV: every scalar key any row has (lists and dicts, e.g. profiles, are left out)."""
    keys = list(dict.fromkeys(k for r in rows for k in r if not isinstance(r[k], list | dict)))
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
