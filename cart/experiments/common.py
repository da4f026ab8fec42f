"""What the studies share: a parallel map with a progress bar, CSV rows, correlations."""

from __future__ import annotations

import csv
import multiprocessing as mp
from collections.abc import Callable, Iterable
from pathlib import Path

import numpy as np
from tqdm import tqdm

from cart.errors import ConfigError


def parallel_map(fn: Callable, args: list, workers: int, desc: str, progress: bool = True) -> list:
    """``[fn(a) for a in args]`` in ``workers`` spawn processes, results in input order."""
    out: list = []
    with tqdm(total=len(args), desc=desc, unit="run", disable=not progress) as bar:
        if workers > 1 and len(args) > 1:
            with mp.get_context("spawn").Pool(min(workers, len(args))) as pool:
                for r in pool.imap(fn, args):
                    out.append(r)
                    bar.update()
        else:
            for a in args:
                out.append(fn(a))
                bar.update()
    return out


def write_csv(path: Path, rows: list[dict]) -> None:
    keys = list(dict.fromkeys(k for r in rows for k in r if not isinstance(r[k], list | dict)))
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)


def pearson(x: Iterable[float], y: Iterable[float]) -> float:
    """Pearson correlation; NaN when either side is constant."""
    x, y = np.asarray(list(x), dtype=float), np.asarray(list(y), dtype=float)
    if len(x) < 2 or x.std() == 0 or y.std() == 0:
        return float("nan")
    return float(np.corrcoef(x, y)[0, 1])


def require_list(values, key: str, lo: float | None = None) -> list:
    """A non-empty list from the config, each entry >= ``lo``; a clear error otherwise."""
    values = list(values or [])
    if not values:
        raise ConfigError(f"{key}: empty; give at least one value")
    if lo is not None and any(v < lo for v in values):
        raise ConfigError(f"{key}={values}: every entry must be >= {lo}")
    return values


def markdown_table(header: list[str], rows: list[list]) -> list[str]:
    def cell(v) -> str:
        return f"{v:.4g}" if isinstance(v, float) else str(v)

    return ["| " + " | ".join(header) + " |", "|---" * len(header) + "|"] + \
        ["| " + " | ".join(cell(v) for v in r) + " |" for r in rows]
