"""Range checks that typed schemas cannot express; each failure names its key."""

from __future__ import annotations

from omegaconf import DictConfig

from cart.errors import ConfigError


def check_range(cfg: DictConfig, key: str, lo: float | None = None, hi: float | None = None,
                strict_lo: bool = False) -> None:
    value = cfg[key]
    if lo is not None and (value <= lo if strict_lo else value < lo):
        bound = f"> {lo}" if strict_lo else f">= {lo}"
        raise ConfigError(f"{key}={value}: must be {bound}" + (f" and <= {hi}" if hi is not None else ""))
    if hi is not None and value > hi:
        raise ConfigError(f"{key}={value}: must be <= {hi}" + (f" and >= {lo}" if lo is not None else ""))


def validate_world(cfg: DictConfig) -> None:
    """Keys shared by every entry point that builds a world."""
    check_range(cfg, "difficulty", 0.0, 1.0)
    if cfg.robot.h0 <= 0:
        raise ConfigError(f"robot.h0={cfg.robot.h0}: must be > 0")
    if cfg.robot.source not in ("builtin", "mjcf"):
        raise ConfigError(f"robot.source={cfg.robot.source!r}: allowed: builtin, mjcf")
