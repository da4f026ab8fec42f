"""The candidate library S of TSS (paper section 3.3).

A sequence xi is ``seq_len`` consecutive decisions (0.4 s each) of (velocity scale alpha,
body-height offset dh). The library holds every constant command of the alpha x dh grid
and, for each grid point, profiles that move to a neighbouring grid point: ``ramp``
(linear over the sequence) and ``step`` (hold the first command for ``step_at`` decisions,
the overlap with the plan it replaces, then switch); and ``brake``: hold any faster grid
command for ``step_at`` decisions, then the slowest alpha at the same dh. A brake plan is a
fast start with its own way out: only its first command is applied before TSS re-plans, so
its label prices going fast now without also pricing holding that speed for the whole
horizon. Order is deterministic and duplicates (profiles that coincide, e.g. every profile
when seq_len is 1) are dropped.
"""

from __future__ import annotations

import hashlib
import itertools
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from cart.config.schema import TssConfig
from cart.errors import ConfigError

PATTERNS = ("constant", "ramp", "step", "brake")

Command = tuple[float, float]  # (alpha, dh)


def command_key(alpha: float, dh: float) -> Command:
    """One command as a dictionary key: rounded to 0.01, finer than any grid step, so that a
    command read back from a trial row or a float32 library compares equal to the grid's."""
    return round(float(alpha), 2), round(float(dh), 2)


def applied_commands(values: ArrayLike) -> np.ndarray:
    """Commands as configured (0.4), not their float32 image (0.4000000059604645) in a library or
    model buffer: the gait is chaotic enough over a course that a 6e-9 difference in alpha turns a
    walk into a fall, so two methods commanding the same must drive the same trajectory."""
    return np.round(np.asarray(values, dtype=np.float64), 6)


def applied_command(alpha: float, dh: float) -> Command:
    """One (alpha, dh) as the controller receives it (:func:`applied_commands`)."""
    a, d = applied_commands([alpha, dh]).tolist()
    return a, d


@dataclass(frozen=True)
class SequenceLibrary:
    sequences: np.ndarray  # [K, seq_len, 2] float32: (alpha, dh) per decision
    patterns: tuple[str, ...]  # per sequence: the pattern that produced it
    decision_dt: float

    @property
    def size(self) -> int:
        return int(self.sequences.shape[0])

    @property
    def seq_len(self) -> int:
        return int(self.sequences.shape[1])

    @property
    def nominal_index(self) -> int:
        """The constant alpha=1, dh=0 sequence (the low-level controller alone)."""
        target = np.array([1.0, 0.0], dtype=np.float32)
        for i, seq in enumerate(self.sequences):
            if np.allclose(seq, target, atol=1e-6):
                return i
        raise ConfigError("tss: the library has no nominal sequence (add 1.0 to tss.alphas and 0.0 to tss.dhs)")

    @property
    def content_hash(self) -> str:
        """Stable across runs and machines: depends only on the sequences and their timing."""
        h = hashlib.sha256()
        h.update(np.round(self.sequences.astype(np.float64), 9).tobytes())
        h.update(f"{self.decision_dt:.9f}".encode())
        return h.hexdigest()[:16]


def _validate(cfg: TssConfig) -> None:
    if cfg.seq_len < 1:
        raise ConfigError(f"tss.seq_len={cfg.seq_len}: must be >= 1")
    if not cfg.alphas or any(a <= 0 for a in cfg.alphas):
        raise ConfigError(f"tss.alphas={list(cfg.alphas)}: must be a non-empty list of positive velocity scales")
    if not cfg.dhs:
        raise ConfigError("tss.dhs: must be a non-empty list of body-height offsets (m)")
    unknown = [p for p in cfg.patterns if p not in PATTERNS]
    if unknown or not cfg.patterns:
        raise ConfigError(f"tss.patterns={list(cfg.patterns)}: allowed: {', '.join(PATTERNS)}")
    if not 1 <= cfg.step_at <= max(cfg.seq_len - 1, 1):
        raise ConfigError(f"tss.step_at={cfg.step_at}: must be in [1, seq_len - 1]")
    if cfg.decision_dt <= 0:
        raise ConfigError(f"tss.decision_dt={cfg.decision_dt}: must be > 0")


def _neighbours(i: int, j: int, n_a: int, n_h: int) -> list[tuple[int, int]]:
    out = [(i + di, j) for di in (-1, 1) if 0 <= i + di < n_a]
    return out + [(i, j + dj) for dj in (-1, 1) if 0 <= j + dj < n_h]


def build_library(cfg: TssConfig) -> SequenceLibrary:
    _validate(cfg)
    alphas, dhs, n = list(cfg.alphas), list(cfg.dhs), cfg.seq_len
    t = np.linspace(0.0, 1.0, n) if n > 1 else np.zeros(1)
    seqs: list[np.ndarray] = []
    names: list[str] = []
    seen: set[bytes] = set()

    def add(seq: np.ndarray, pattern: str) -> None:
        key = np.round(seq, 9).tobytes()
        if key not in seen:
            seen.add(key)
            seqs.append(seq)
            names.append(pattern)

    grid = list(itertools.product(range(len(alphas)), range(len(dhs))))
    if "constant" in cfg.patterns:
        for i, j in grid:
            add(np.tile([alphas[i], dhs[j]], (n, 1)), "constant")
    for pattern in ("ramp", "step"):
        if pattern not in cfg.patterns:
            continue
        for i, j in grid:
            start = np.array([alphas[i], dhs[j]])
            for k, m in _neighbours(i, j, len(alphas), len(dhs)):
                end = np.array([alphas[k], dhs[m]])
                if pattern == "ramp":
                    seq = start + (end - start) * t[:, None]
                else:
                    seq = np.where((np.arange(n) < cfg.step_at)[:, None], start, end)
                add(seq, pattern)
    if "brake" in cfg.patterns:
        slowest = min(range(len(alphas)), key=lambda i: alphas[i])
        held = (np.arange(n) < cfg.step_at)[:, None]
        for i, j in grid:
            if i != slowest:
                add(np.where(held, [alphas[i], dhs[j]], [alphas[slowest], dhs[j]]), "brake")
    return SequenceLibrary(np.asarray(seqs, dtype=np.float32), tuple(names), float(cfg.decision_dt))
