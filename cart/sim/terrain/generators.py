"""Heightfield tile shapes: pure numpy functions of a seeded generator and a difficulty.

Each generator returns heights of shape (ny, nx) in metres relative to the tile's entry
level, whose first and last columns are the tile's edges. Shapes fade to the entry level
(or, for slopes and stairs, to a known exit level) at the edges so neighbouring tiles
join without steps.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from cart.config.schema import GeneratorRanges


def lerp(lo_hi: list[float], difficulty: float) -> float:
    lo, hi = lo_hi
    return lo + (hi - lo) * difficulty


def _edge_taper(nx: int, res: float, width: float = 0.3) -> np.ndarray:
    """1 in the tile's interior, falling to 0 over ``width`` metres at the x edges."""
    x = np.arange(nx) * res
    dist = np.minimum(x, x[-1] - x)
    return np.clip(dist / width, 0.0, 1.0)


def flat(rng: np.random.Generator, ny: int, nx: int, res: float, difficulty: float,
         ranges: GeneratorRanges) -> np.ndarray:
    return np.zeros((ny, nx))


def rough(rng: np.random.Generator, ny: int, nx: int, res: float, difficulty: float,
          ranges: GeneratorRanges) -> np.ndarray:
    """Smooth random bumps of amplitude +-a (a grows with difficulty) plus fine grain."""
    amp = lerp(ranges.rough_amplitude, difficulty)
    step = max(1, int(round(ranges.rough_cell / res)))
    coarse = rng.uniform(-1.0, 1.0, size=(ny // step + 2, nx // step + 2))
    yi, xi = np.arange(ny) / step, np.arange(nx) / step
    y0, x0 = np.floor(yi).astype(int), np.floor(xi).astype(int)
    ty, tx = (yi - y0)[:, None], (xi - x0)[None, :]
    c00 = coarse[np.ix_(y0, x0)]
    c01 = coarse[np.ix_(y0, x0 + 1)]
    c10 = coarse[np.ix_(y0 + 1, x0)]
    c11 = coarse[np.ix_(y0 + 1, x0 + 1)]
    smooth = (c00 * (1 - tx) + c01 * tx) * (1 - ty) + (c10 * (1 - tx) + c11 * tx) * ty
    grain = rng.uniform(-1.0, 1.0, size=(ny, nx))
    heights = amp * (0.9 * smooth + 0.1 * grain)
    return heights * _edge_taper(nx, res)[None, :]


def boxes(rng: np.random.Generator, ny: int, nx: int, res: float, difficulty: float,
          ranges: GeneratorRanges) -> np.ndarray:
    """Discrete raised blocks of random footprint; their height grows with difficulty."""
    top = lerp(ranges.box_height, difficulty)
    heights = np.zeros((ny, nx))
    margin = int(round(0.3 / res))
    lo, hi = ranges.box_size
    mean_area = ((lo + hi) / 2) ** 2
    count = int(ranges.box_fill * (nx * ny * res * res) / mean_area)
    for _ in range(count):
        sx = int(round(rng.uniform(lo, hi) / res))
        sy = int(round(rng.uniform(lo, hi) / res))
        x0 = int(rng.integers(margin, max(margin + 1, nx - margin - sx)))
        y0 = int(rng.integers(0, max(1, ny - sy)))
        h = rng.uniform(0.5, 1.0) * top
        block = heights[y0:y0 + sy, x0:x0 + sx]
        np.maximum(block, h, out=block)
    return heights


def _ramp_profile(nx: int, res: float, rise: float) -> np.ndarray:
    """Flat approach, a ramp over the tile's middle 60 %, and a plateau after the crest."""
    x = np.arange(nx) * res
    length = x[-1]
    t = np.clip((x - 0.2 * length) / (0.6 * length), 0.0, 1.0)
    return rise * t


def slope_up(rng: np.random.Generator, ny: int, nx: int, res: float, difficulty: float,
             ranges: GeneratorRanges) -> np.ndarray:
    # +-10 % per tile, so courses (and evaluation trials) on slopes differ by seed
    angle = np.radians(lerp(ranges.slope_deg, difficulty) * rng.uniform(0.9, 1.1))
    rise = np.tan(angle) * 0.6 * (nx - 1) * res
    return np.broadcast_to(_ramp_profile(nx, res, rise), (ny, nx)).copy()


def slope_down(rng: np.random.Generator, ny: int, nx: int, res: float, difficulty: float,
               ranges: GeneratorRanges) -> np.ndarray:
    return -slope_up(rng, ny, nx, res, difficulty, ranges)


def stairs(rng: np.random.Generator, ny: int, nx: int, res: float, difficulty: float,
           ranges: GeneratorRanges) -> np.ndarray:
    """A flight up, a landing, and a flight down: riser height grows with difficulty; riser
    and tread vary +-10 % per tile, so courses on stairs differ by seed."""
    rise = lerp(ranges.stair_height, difficulty) * rng.uniform(0.9, 1.1)
    tread = ranges.stair_length * rng.uniform(0.9, 1.1)
    x = np.arange(nx) * res
    length = x[-1]
    n_steps = max(1, int((length / 2 - 0.3) / tread))
    # Step k (1..n) starts k - 1 treads after the 0.3 m approach, going up; mirrored going down.
    up = np.where(x >= 0.3, np.floor((x - 0.3) / tread) + 1, 0).clip(0, n_steps)
    down = np.where(x <= length - 0.3, np.floor((length - 0.3 - x) / tread) + 1, 0).clip(0, n_steps)
    profile = rise * np.minimum(up, down)
    return np.broadcast_to(profile, (ny, nx)).copy()


Generator = Callable[[np.random.Generator, int, int, float, float, GeneratorRanges], np.ndarray]

GENERATORS: dict[str, Generator] = {
    "flat": flat,
    "rough": rough,
    "boxes": boxes,
    "slope_up": slope_up,
    "slope_down": slope_down,
    "stairs": stairs,
}
