"""Trained models for evaluation: loaded once per process, refused unless made for this world."""

from __future__ import annotations

from omegaconf import DictConfig, OmegaConf

from cart.modules.model_io import check_compatible, load_model
from cart.tss import build_library

_models: dict = {}  # path -> (model, card): every trial in a worker process reuses one load


def load_checkpoint(path: str, cfg: DictConfig | None = None):
    """The model in ``path`` (cached per process); with ``cfg``, refused unless it was trained
    for this world (robot, observation sizes, TSS library)."""
    if path not in _models:
        _models[path] = load_model(path)
    model, card = _models[path]
    if cfg is not None:
        check_compatible(card, str(cfg.robot.name), build_library(OmegaConf.to_object(cfg.tss)),
                         [int(cfg.task.image_height), int(cfg.task.image_width)],
                         int(cfg.task.scan_rows) * int(cfg.task.scan_cols), int(cfg.task.proprio_window), path,
                         str(cfg.controller._target_))
    return model
