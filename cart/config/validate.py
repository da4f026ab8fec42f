"""Checks that typed schemas cannot express (ranges, untyped top-level keys, cross-key
rules), run before any work; each failure is one :class:`ConfigError` naming its key.

``validate_world`` serves every entry point that builds a world, ``validate_labelling``
the ones that label rollouts, ``validate_training`` train.py. Legal but surely wrong values
(more workers than cores) give a one-line warning on stderr instead.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Mapping
from dataclasses import fields

from omegaconf import DictConfig, OmegaConf

from cart.config.schema import DecisionRuleKeys
from cart.errors import ConfigError

MAX_SEQ_LEN = 16  # 6.4 s of look-ahead at 0.4 s: every candidate is rolled out this long per sample
MAX_WORKERS = 256


def number(cfg: DictConfig, key: str) -> float:
    """The numeric value at ``key``; a string, list or missing value is refused."""
    value = OmegaConf.select(cfg, key, default=None)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{key}={value!r}: must be a number")
    return value


def check_unit_interval(key: str, pair) -> None:
    """A [lo, hi] range inside [0, 1] (difficulty ranges)."""
    lo, hi = pair
    if not 0.0 <= lo <= hi <= 1.0:
        raise ConfigError(f"{key}={[lo, hi]}: must satisfy 0 <= lo <= hi <= 1")


def check_range(cfg: DictConfig, key: str, lo: float | None = None, hi: float | None = None,
                strict_lo: bool = False, strict_hi: bool = False, integer: bool = False) -> float:
    value = number(cfg, key)
    if integer and not float(value).is_integer():
        raise ConfigError(f"{key}={value}: must be a whole number")
    low_bad = lo is not None and (value <= lo if strict_lo else value < lo)
    high_bad = hi is not None and (value >= hi if strict_hi else value > hi)
    if low_bad or high_bad:
        parts = []
        if lo is not None:
            parts.append(f"> {lo}" if strict_lo else f">= {lo}")
        if hi is not None:
            parts.append(f"< {hi}" if strict_hi else f"<= {hi}")
        raise ConfigError(f"{key}={value}: must be {' and '.join(parts)}")
    return value


def warn(message: str) -> None:
    print(f"warning: {message}", file=sys.stderr)


def check_workers(cfg: DictConfig, key: str) -> None:
    workers = check_range(cfg, key, 1, MAX_WORKERS, integer=True)
    cores = os.cpu_count() or 1
    if workers > cores:
        warn(f"{key}={workers} exceeds this machine's {cores} cores: processes will compete, not speed up")


RULE_KEYS = tuple(f.name for f in fields(DecisionRuleKeys))


def check_decision_rule(values: Mapping, prefix: str) -> None:
    """The decision-rule keys (``DecisionRuleKeys``) in ``values`` (``eval``, ``aggregate.rule``),
    named ``prefix.<key>`` in errors; null: the model's own."""
    if not isinstance(values, Mapping):
        raise ConfigError(f"{prefix}={values!r}: must be a mapping of decision-rule keys ({', '.join(RULE_KEYS)})")

    def refuse(key: str, what: str) -> None:
        raise ConfigError(f"{prefix}.{key}={values.get(key)!r}: must be {what} or null (the model's own)")

    def bounded(key: str, lo: float, strict: bool, what: str, whole: bool = False) -> None:
        value = values.get(key)
        if value is None:
            return
        if isinstance(value, bool) or not isinstance(value, int if whole else (int, float)) or \
                (value <= lo if strict else value < lo):
            refuse(key, what)

    bounded("margin", 0.0, False, ">= 0 (J units)")
    gate = values.get("fall_gate")
    if gate is not None and (isinstance(gate, bool) or not isinstance(gate, (int, float)) or not 0.0 <= gate < 1.0):
        raise ConfigError(f"{prefix}.fall_gate={gate!r}: must be a probability in [0, 1) or null (no gate)")
    bounded("fall_cost", 0.0, False, ">= 0 (J of a predicted fall)")
    bounded("speedup_after", 1, False, "a whole number of decisions >= 1 (1: a faster command applies at once)",
            whole=True)
    bounded("speedup_cost", 0.0, False, ">= 0 (J a faster command must promise)")
    bounded("max_alpha_step", 0.0, True, "> 0 (the largest change of alpha per decision)")
    if values.get("hold") is not None and not isinstance(values.get("hold"), bool):
        refuse("hold", "true or false")


def validate_world(cfg: DictConfig) -> None:
    """Keys shared by every entry point that builds a world."""
    check_range(cfg, "difficulty", 0.0, 1.0)
    check_range(cfg, "seed", 0, integer=True)
    if number(cfg, "robot.h0") <= 0:
        raise ConfigError(f"robot.h0={cfg.robot.h0}: must be > 0")
    if cfg.robot.source not in ("builtin", "mjcf"):
        raise ConfigError(f"robot.source={cfg.robot.source!r}: allowed: builtin, mjcf")
    # Contacts of these servo gains are stable only at small steps; 0.01 s already fails.
    check_range(cfg, "physics.timestep", 0.0, 0.005, strict_lo=True)
    check_range(cfg, "physics.control_substeps", 1, 100, integer=True)
    check_range(cfg, "task.speed", 0.0, 3.0)
    # Three stride-2 convolutions need a few pixels left; the paper's images are 360 x 640.
    check_range(cfg, "task.image_height", 16, 1080, integer=True)
    check_range(cfg, "task.image_width", 16, 1920, integer=True)
    check_range(cfg, "task.proprio_window", 1, 500, integer=True)
    check_range(cfg, "task.scan_rows", 1, 256, integer=True)
    check_range(cfg, "task.scan_cols", 1, 256, integer=True)
    check_range(cfg, "terrain.paradox_rate", 0.0, 1.0)
    span = cfg.terrain.get("tile_length_range")
    if span is not None and not (len(span) == 2 and 0.5 <= float(span[0]) <= float(span[1]) <= 20.0):
        raise ConfigError(f"terrain.tile_length_range={list(span)}: must be [lo, hi] metres with 0.5 <= lo <= hi <= 20")


def validate_labelling(cfg: DictConfig) -> None:
    """The world plus the TSS library timing and the dataset keys."""
    validate_world(cfg)
    check_range(cfg, "tss.seq_len", 1, MAX_SEQ_LEN, integer=True)
    check_range(cfg, "tss.decision_dt", 0.0, 5.0, strict_lo=True)
    tick = float(cfg.physics.timestep) * int(cfg.physics.control_substeps)
    ticks = float(cfg.tss.decision_dt) / tick
    if round(ticks) < 1 or abs(ticks - round(ticks)) > 1e-6:
        raise ConfigError(f"tss.decision_dt={cfg.tss.decision_dt}: must be a whole number (>= 1) of control ticks "
                          f"(physics.timestep x physics.control_substeps = {tick:g} s)")
    check_range(cfg, "data.num_samples", 1, integer=True)
    check_range(cfg, "data.shard_size", 1, 100_000, integer=True)
    check_workers(cfg, "data.workers")
    check_range(cfg, "data.max_decisions", 1, 10_000, integer=True)
    check_range(cfg, "data.warmup_decisions", 0, 10_000, integer=True)
    check_range(cfg, "data.batch_size", 1, 65_536, integer=True)
    check_range(cfg, "data.val_fraction", 0.0, 1.0, strict_lo=True, strict_hi=True)
    check_range(cfg, "data.test_fraction", 0.0, 1.0, strict_hi=True)
    if cfg.data.val_fraction + cfg.data.test_fraction >= 1.0:
        raise ConfigError(f"data.val_fraction + data.test_fraction = "
                          f"{cfg.data.val_fraction + cfg.data.test_fraction:g}: must be < 1 (training needs episodes)")
    check_range(cfg, "data.loader_workers", 0, MAX_WORKERS, integer=True)


def validate_training(cfg: DictConfig) -> None:
    """train.py: labelling plus the model and the trainer."""
    validate_labelling(cfg)
    check_range(cfg, "model.ext_dropout", 0.0, 1.0)
    if OmegaConf.select(cfg, "trainer.max_epochs", default=None) is not None:
        check_range(cfg, "trainer.max_epochs", 1, 100_000, integer=True)  # -1 would mean: never stop
    check_range(cfg, "aggregate.rounds", 0, 100, integer=True)
    check_range(cfg, "aggregate.samples", 1, integer=True)
    check_range(cfg, "aggregate.explore", 0.0, 1.0)
    check_range(cfg, "aggregate.epochs", 1, 10_000, integer=True)
    check_range(cfg, "aggregate.val_trials", 0, 10_000, integer=True)
    check_range(cfg, "aggregate.fall_window", 0, 100, integer=True)
    if OmegaConf.select(cfg, "aggregate.paradox_rate", default=None) is not None:
        check_range(cfg, "aggregate.paradox_rate", 0.0, 1.0)
    check_decision_rule(OmegaConf.select(cfg, "aggregate.rule", default=None) or {}, "aggregate.rule")
    check_range(cfg, "falls.samples", 0, integer=True)
    check_range(cfg, "falls.window", 1, 100, integer=True)
    check_range(cfg, "falls.max_decisions", 1, 10_000, integer=True)
    check_unit_interval("falls.difficulty_range", cfg.falls.difficulty_range)
