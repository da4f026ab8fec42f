"""What the studies share: a parallel map with a progress bar, correlations, checked lists, tables."""

from __future__ import annotations

from collections.abc import Callable, Iterable

import numpy as np
from tqdm import tqdm

from cart.errors import ConfigError
from cart.parallel import spawn_imap


def parallel_map(fn: Callable, args: list, workers: int, desc: str, progress: bool = True) -> list:
    """``[fn(a) for a in args]`` in ``workers`` spawn processes, results in input order, with a progress bar."""
    return list(tqdm(spawn_imap(fn, args, workers), total=len(args), desc=desc, unit="run", disable=not progress))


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
