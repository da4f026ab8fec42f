"""Trained models for evaluation: loaded once per process, refused unless made for this world."""

from __future__ import annotations

import os

from omegaconf import DictConfig, OmegaConf

from cart.modules.model_io import check_compatible, load_model
from cart.tss import build_library

# path -> (the file's stamp, model, card): every trial in a worker process reuses one load, and a file
# rewritten since (a selection rule stored, e.g. by train.py before its final evaluation) loads again
_models: dict = {}


def _stamp(path: str) -> tuple[int, int, int]:
    st = os.stat(path)
    return st.st_mtime_ns, st.st_size, st.st_ino


def load_checkpoint(path: str, cfg: DictConfig | None = None):
    """The model in ``path`` (cached per process while the file is unchanged); with ``cfg``, refused
    unless it was trained for this world (robot, observation sizes, TSS library)."""
    stamp = _stamp(path) if os.path.exists(path) else None  # a missing file: load_model's own error
    if path not in _models or _models[path][0] != stamp:
        _models[path] = (stamp, *load_model(path))
    _, model, card = _models[path]
    if cfg is not None:
        check_compatible(card, str(cfg.robot.name), build_library(OmegaConf.to_object(cfg.tss)),
                         [int(cfg.task.image_height), int(cfg.task.image_width)],
                         int(cfg.task.scan_rows) * int(cfg.task.scan_cols), int(cfg.task.proprio_window), path,
                         str(cfg.controller._target_))
    return model
