"""Map a picklable function over arguments in spawn processes (MuJoCo and torch are not fork-safe)."""

from __future__ import annotations

import multiprocessing as mp
from collections.abc import Callable, Iterator


def spawn_imap(fn: Callable, args: list, workers: int, ordered: bool = True,
               initializer: Callable[[], None] | None = None) -> Iterator:
    """Results of ``fn(a)`` as they come: in ``workers`` processes, or in this one for a single worker or task."""
    if workers > 1 and len(args) > 1:
        with mp.get_context("spawn").Pool(min(workers, len(args)), initializer=initializer) as pool:
            yield from (pool.imap if ordered else pool.imap_unordered)(fn, args)
    else:
        yield from map(fn, args)
