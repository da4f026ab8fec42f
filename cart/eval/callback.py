"""A Lightning callback that drives the robot with the model being trained.

Every ``every_n_epochs`` validation epochs and once at the end of fitting it runs a few
closed-loop trials of the model (``cart``) and of model-free baselines on the run's
world, in this process, and logs success rate, completion time, roll/pitch/yaw rate
variance, rollout cost and CART's average improvement to every logger (a wandb table
too). Offline ranking metrics can improve while driving does not; this shows both.
"""

from __future__ import annotations

import lightning as L
from lightning.pytorch.loggers import WandbLogger
from omegaconf import DictConfig

from cart.errors import ConfigError
from cart.eval.eval_config import TrialKey
from cart.eval.policies import MODEL_FREE
from cart.eval.runner import run_one
from cart.eval.statistics import AXES, improvements, method_summary

TABLE_COLUMNS = ["method", "success_rate", "time", "angular_rate_var", "cost",
                 *(f"{a}_rate_var" for a in AXES)]


class ClosedLoopEvaluation(L.Callback):
    def __init__(self, every_n_epochs: int = 10, trials: int = 2, methods: list[str] | None = None,
                 difficulty: float | None = None, max_decisions: int = 15, seed_offset: int = 2_000_000,
                 at_fit_end: bool = True) -> None:
        methods = list(methods or ["nominal", "cart"])
        for m in methods:
            if m not in MODEL_FREE + ("cart",):
                raise ConfigError(f"callbacks.closed_loop.methods: {m!r} not allowed here; allowed: "
                                  + ", ".join(MODEL_FREE + ("cart",)))
        if every_n_epochs < 1 or trials < 1 or max_decisions < 1:
            raise ConfigError("callbacks.closed_loop: every_n_epochs, trials and max_decisions must be >= 1")
        self.every_n_epochs, self.trials, self.methods = every_n_epochs, trials, methods
        self.difficulty, self.max_decisions, self.seed_offset = difficulty, max_decisions, seed_offset
        self.at_fit_end = at_fit_end
        self.world: DictConfig | None = None

    def bind_world(self, cfg: DictConfig) -> None:
        """The run's config (robot, terrain, task, ...): train.py passes it after instantiation."""
        self.world = cfg

    def on_validation_epoch_end(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        if trainer.sanity_checking or trainer.fast_dev_run or (trainer.current_epoch + 1) % self.every_n_epochs:
            return
        self.evaluate(trainer, pl_module, "closed_loop")

    def on_fit_end(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        if self.at_fit_end and not trainer.fast_dev_run:
            self.evaluate(trainer, pl_module, "closed_loop_final")

    def evaluate(self, trainer: L.Trainer, pl_module: L.LightningModule, prefix: str) -> dict:
        if trainer.global_rank != 0:  # under DDP one process drives; the others would repeat it
            return {}
        if self.world is None:
            raise ConfigError("callbacks.closed_loop: no world config bound (train.py calls bind_world(cfg))")
        cfg = self.world.copy()
        cfg.eval.update(split="validation", validation_seed_offset=self.seed_offset, max_decisions=self.max_decisions)
        difficulty = float(cfg.difficulty if self.difficulty is None else self.difficulty)
        was_training = pl_module.training
        rows = [run_one(cfg, TrialKey(str(cfg.terrain.name), difficulty, m, i),
                        model=pl_module if m == "cart" else None)
                for m in self.methods for i in range(self.trials)]
        pl_module.train(was_training)
        summary = method_summary(rows, n_boot=1)
        metrics = {f"{prefix}/{k}/{m}": float(s[k]) for m, s in summary.items()
                   for k in ("success_rate", "time", "angular_rate_var", "cost")}
        metrics.update({f"{prefix}/avg_improvement/{b}": v for b, v in improvements(summary).items()})
        for logger in trainer.loggers:
            logger.log_metrics(metrics, step=trainer.global_step)
            if isinstance(logger, WandbLogger):
                logger.log_table(f"{prefix}/table", columns=TABLE_COLUMNS,
                                 data=[[m, *(float(s[c]) for c in TABLE_COLUMNS[1:])] for m, s in summary.items()])
        return metrics
