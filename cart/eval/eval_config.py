"""What an evaluation runs, read from its config: scenarios, seed splits, the robust oracle's
noise, which checkpoint each model-based method uses, and the config's validation."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from omegaconf import DictConfig

from cart.config.groups import load_option
from cart.config.validate import check_decision_rule
from cart.data.collect import EpisodeSeeds
from cart.errors import ConfigError
from cart.eval.checkpoints import load_checkpoint
from cart.eval.policies import MODEL_BASED, MODEL_FREE, look_commands
from cart.logs import check_record
from cart.sim.setup import check_controller_accepts
from cart.sim.state_noise import StateNoise

SPLITS = ("test", "validation")


@dataclass(frozen=True)
class TrialKey:
    terrain: str
    difficulty: float
    method: str
    trial: int

    @property
    def name(self) -> str:
        """A file name for the trial, e.g. ``rough-d0.70-cart-003``."""
        return f"{self.terrain}-d{self.difficulty:.2f}-{self.method}-{self.trial:03d}"


def scenarios(cfg: DictConfig) -> list[tuple[str, float]]:
    terrains = list(cfg.eval.terrains) if cfg.eval.terrains else [str(cfg.terrain.name)]
    difficulties = list(cfg.eval.difficulties) if cfg.eval.difficulties else [float(cfg.difficulty)]
    return [(t, float(d)) for t in terrains for d in difficulties]


def scenario_config(cfg: DictConfig, terrain: str, difficulty: float) -> DictConfig:
    """The run's config with the scenario's terrain (a conf/terrain option) and difficulty."""
    out = cfg.copy()
    if terrain != cfg.terrain.name:
        out.terrain = load_option("terrain", terrain, "eval.terrains")
    out.difficulty = float(difficulty)
    return out


def state_noise(cfg: DictConfig) -> tuple[StateNoise, int]:
    """The robust oracle's noise (scaled) and its number of state copies."""
    n = cfg.eval.noise
    noise = StateNoise(float(n.joint_vel), float(n.base_rate), float(n.base_vel), float(n.height))
    return noise.scaled(float(n.scale)), int(n.copies)


def checkpoint_for(cfg: DictConfig, method: str) -> str | None:
    """``eval.checkpoints[method]`` if given, else ``ckpt``; None for model-free methods."""
    if method not in MODEL_BASED:
        return None
    return str((cfg.eval.checkpoints or {}).get(method) or cfg.ckpt or "") or None


def split_offset(cfg: DictConfig) -> int:
    """First course seed of ``eval.split``: test and validation seeds never overlap (validated)."""
    return int(cfg.eval.seed_offset if cfg.eval.split == "test" else cfg.eval.validation_seed_offset)


def course_seeds(seed: int, difficulty: float) -> EpisodeSeeds:
    """One integer seeds both the course and the policy's random stream."""
    return EpisodeSeeds(seed, float(difficulty), np.random.default_rng(seed))


def trial_seeds(cfg: DictConfig, trial: int) -> EpisodeSeeds:
    """The same course and random stream for every method: trial i of the split's seed set."""
    return course_seeds(split_offset(cfg) + trial, float(cfg.difficulty))


def validate_eval(cfg: DictConfig) -> None:
    check_record(str(cfg.record))
    allowed = ", ".join(MODEL_FREE + MODEL_BASED)
    if cfg.eval.trials <= 0:
        raise ConfigError(f"eval.trials={cfg.eval.trials}: must be >= 1")
    if not cfg.eval.methods:
        raise ConfigError(f"eval.methods: empty; allowed: {allowed}")
    for m in cfg.eval.methods:
        if m not in MODEL_FREE + MODEL_BASED:
            raise ConfigError(f"eval.methods: unknown method {m!r}; allowed: {allowed}")
    for m, path in (cfg.eval.checkpoints or {}).items():
        if path and m not in MODEL_BASED:
            raise ConfigError(f"eval.checkpoints: {m!r} is not a model-based method; allowed: {', '.join(MODEL_BASED)}")
    if cfg.eval.split not in SPLITS:
        raise ConfigError(f"eval.split={cfg.eval.split!r}: allowed: {', '.join(SPLITS)}")
    test, val = int(cfg.eval.seed_offset), int(cfg.eval.validation_seed_offset)
    if abs(test - val) < max(int(cfg.eval.trials), 100_000):
        raise ConfigError(f"eval.validation_seed_offset={val}: must be >= 100000 away from eval.seed_offset={test}, "
                          "so validation and test courses never overlap")
    n = cfg.eval.noise
    for key in ("joint_vel", "base_rate", "base_vel", "height", "scale"):
        if n[key] < 0:
            raise ConfigError(f"eval.noise.{key}={n[key]}: must be >= 0")
    if not 1 <= n.copies <= 32:
        raise ConfigError(f"eval.noise.copies={n.copies}: must be in [1, 32]")
    check_decision_rule(cfg.eval, "eval")
    look_commands(cfg.eval, cfg.eval.methods)
    if cfg.eval.max_decisions <= 0:
        raise ConfigError(f"eval.max_decisions={cfg.eval.max_decisions}: must be >= 1")
    for d in cfg.eval.difficulties or []:
        if not 0.0 <= d <= 1.0:
            raise ConfigError(f"eval.difficulties: {d} is outside [0, 1]")
    for terrain, _ in scenarios(cfg):
        if terrain != cfg.terrain.name:
            load_option("terrain", terrain, "eval.terrains")
    check_controller_accepts(cfg)
    missing = [m for m in cfg.eval.methods if m in MODEL_BASED and not checkpoint_for(cfg, m)]
    if missing:
        raise ConfigError(f"ckpt: required by {', '.join(missing)} (or eval.checkpoints.<method>=PATH)")
    for m in cfg.eval.methods:
        if m in MODEL_BASED:
            load_checkpoint(checkpoint_for(cfg, m), cfg)  # fail now, clearly, rather than in every worker
