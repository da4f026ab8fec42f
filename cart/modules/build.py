"""The model a run's composed config describes (``cfg.model``, input widths interpolated from
the observation spec), for the library it scores. Checkpoints are rebuilt by
``cart.modules.model_io`` instead, which instantiates nothing a file names."""

from __future__ import annotations

import torch
from hydra.utils import instantiate
from omegaconf import DictConfig

from cart.modules.cart_module import CARTModule
from cart.tss import SequenceLibrary


def build_model(cfg: DictConfig, library: SequenceLibrary, class_names: dict | None = None) -> CARTModule:
    return instantiate(cfg.model, sequences=torch.from_numpy(library.sequences),
                       nominal_index=library.nominal_index, class_names=class_names)
