"""The main job: labelled rollouts (generated or reused by config hash) -> CART -> checkpoint.

``python train.py robot=anymal terrain=rough`` (the top-level ``train.py`` calls
:func:`main`). Returns the validation regret, so Hydra sweepers can optimise it.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import hydra
import lightning as L
import torch
from hydra.core.hydra_config import HydraConfig
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf, open_dict

import cart.config.store  # noqa: F401  (registers the config schemas)
from cart.config.paths import CONF_DIR
from cart.config.run_record import record_run
from cart.config.validate import validate_training
from cart.data.datamodule import CartDataModule
from cart.data.generation import generate, generate_fall_data
from cart.errors import ConfigError, report_errors
from cart.eval.jsonsafe import json_safe
from cart.modules.build import build_model
from cart.modules.cart_module import CARTModule
from cart.modules.model_io import load_model, save_model
from cart.tss import build_library

SWEEP_METRIC = "val/regret"


def instantiate_all(node: DictConfig | None) -> list:
    """Objects from a dict of ``_target_`` configs (callbacks, loggers); null entries skipped."""
    if not node:
        return []
    return [instantiate(v) for v in node.values() if v is not None and "_target_" in v]


def check_model_config(cfg: DictConfig) -> None:
    """Build the model once before any work, so a bad ``model.*`` value is one line now,
    not a traceback after labelling."""
    try:
        build_model(cfg, build_library(OmegaConf.to_object(cfg.tss)))
    except ConfigError:
        raise
    except Exception as err:  # Hydra's instantiate wraps the constructor's TypeError / ValueError
        cause = err.__cause__ or err
        raise ConfigError(f"model: cannot build the model from this config: {str(cause).splitlines()[0]}") from None


def check_run_dir(cfg: DictConfig, out_dir: Path) -> None:
    """A finished run is never replaced silently: resume it (ckpt_path) or say overwrite=true."""
    if (out_dir / "model.pt").exists() and not (cfg.overwrite or cfg.resume or cfg.ckpt_path):
        raise ConfigError(f"hydra.run.dir: {out_dir} holds a finished run (model.pt); use a new directory, "
                          "resume=true (aggregation rounds) or ckpt_path=<run>/checkpoints/last.ckpt to continue, "
                          "or overwrite=true; nothing was changed")


def check_resumable(path: Path) -> None:
    """A Lightning checkpoint to resume from must unpickle as tensors and plain data only;
    Lightning's own load then meets nothing else (a file that names code is refused here)."""
    if not path.is_file():
        raise ConfigError(f"ckpt_path: no checkpoint file at {path}")
    try:
        blob = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # torch raises assorted types; its advice (weights_only=False) is never shown
        raise ConfigError(f"ckpt_path: {path} is not a readable Lightning checkpoint of tensors and plain data "
                          f"({type(err).__name__})") from None
    if not isinstance(blob, dict) or "state_dict" not in blob or "epoch" not in blob:
        raise ConfigError(f"ckpt_path: {path} is not a Lightning training checkpoint "
                          "(e.g. <run>/checkpoints/last.ckpt)")


def fit(cfg: DictConfig, data_dirs: list[str], loggers: list) -> tuple[CARTModule, dict[str, float], bool]:
    """Train CART on the datasets in ``data_dirs``; the model, its validation metrics, and
    whether this was a fast_dev_run (then nothing after training runs)."""
    library = build_library(OmegaConf.to_object(cfg.tss))
    dm = CartDataModule(data_dirs, batch_size=cfg.data.batch_size, val_fraction=cfg.data.val_fraction,
                        num_workers=cfg.data.loader_workers, split_seed=int(cfg.seed),
                        test_fraction=cfg.data.test_fraction, curriculum_epochs=int(cfg.data.curriculum_epochs))
    dm.setup()
    model = build_model(cfg, library, dm.train_set.vocab)
    callbacks = instantiate_all(cfg.callbacks)
    for cb in callbacks:
        if hasattr(cb, "bind_world"):  # closed-loop callbacks drive the run's own world
            cb.bind_world(cfg)
    # a curriculum's training set changes each epoch: the loader is rebuilt every epoch
    reload = {"reload_dataloaders_every_n_epochs": 1} if cfg.data.curriculum_epochs > 1 else {}
    trainer: L.Trainer = instantiate(cfg.trainer, callbacks=callbacks, logger=loggers or False, **reload)
    trainer.fit(model, datamodule=dm, ckpt_path=cfg.ckpt_path)
    metrics = {k: float(v) for k, v in trainer.callback_metrics.items() if k.startswith("val/")}
    best = getattr(trainer.checkpoint_callback, "best_model_path", "") if trainer.checkpoint_callback else ""
    if cfg.test and not trainer.fast_dev_run:
        tested = trainer.test(model, datamodule=dm, ckpt_path=best or None, verbose=False)
        metrics.update({k: float(v) for k, v in (tested[0] if tested else {}).items()})
    return model, metrics, bool(trainer.fast_dev_run)


def train(cfg: DictConfig, out_dir: Path) -> dict[str, float]:
    L.seed_everything(int(cfg.seed), workers=True)
    if cfg.ckpt_path:
        check_resumable(Path(cfg.ckpt_path))
    summary = generate(cfg)
    falls = generate_fall_data(cfg)
    data_dirs = [summary["dir"], *([falls["dir"]] if falls else [])]
    base = out_dir / "aggregate" / "round_00" / "model.pt"
    loggers = instantiate_all(cfg.logger)
    config = OmegaConf.to_container(cfg, resolve=True)
    if cfg.resume and base.exists():  # the base model is trained: continue with the aggregation rounds
        metrics, fast_dev_run = dict(load_model(base)[1].metrics), False
    else:
        model, metrics, fast_dev_run = fit(cfg, data_dirs, loggers)
        save_model(out_dir / "model.pt", model, config, metrics)
    if cfg.aggregate.rounds and not fast_dev_run:
        from cart.aggregation import run_rounds

        last = run_rounds(cfg, out_dir / "model.pt" if not base.exists() else base, [Path(d) for d in data_dirs],
                          out_dir, loggers)
        final = json.loads((last.parent / "round.json").read_text()) if last != base else {}
        metrics.update({k: v for k, v in final.items() if k.startswith("aggregate/")})
        model, _ = load_model(last)
        save_model(out_dir / "model.pt", model, config, metrics)
    if "wandb" in sys.modules and sys.modules["wandb"].run is not None:
        sys.modules["wandb"].finish()  # now, so its sign-off lines come before our summary line
    OmegaConf.save(cfg, out_dir / "config.yaml", resolve=True)
    (out_dir / "metrics.json").write_text(json.dumps(metrics, indent=2, sort_keys=True))
    if cfg.selection.margins and not fast_dev_run:
        from cart.eval.margin import choose_margin

        chosen = choose_margin(cfg, out_dir / "model.pt", list(cfg.selection.margins), int(cfg.selection.trials),
                               out_dir / "selection")
        metrics["selection/margin"] = chosen["margin"]
    if cfg.final_eval and not fast_dev_run:
        metrics["evaluation"] = final_evaluation(cfg, out_dir)
    return metrics


def final_evaluation(cfg: DictConfig, out_dir: Path) -> dict:
    """The saved model against the baselines (``eval``), report in ``out_dir/evaluation``."""
    from cart.eval.evaluation import evaluate

    eval_cfg = cfg.copy()
    with open_dict(eval_cfg):
        eval_cfg.ckpt = str(out_dir / "model.pt")
    result = evaluate(eval_cfg, out_dir / "evaluation")
    (out_dir / "evaluation" / "result.json").write_text(json.dumps(json_safe(result), indent=2))
    return result


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="train")
@report_errors
def main(cfg: DictConfig) -> float:
    out_dir = Path(HydraConfig.get().runtime.output_dir)
    validate_training(cfg)
    check_model_config(cfg)
    check_run_dir(cfg, out_dir)
    if cfg.selection.margins:
        from cart.eval.margin import check_margin_dirs

        check_margin_dirs(cfg, list(cfg.selection.margins), int(cfg.selection.trials), out_dir / "selection")
    record_run(cfg, out_dir)
    metrics = train(cfg, out_dir)
    summary = {"run_dir": str(out_dir), **{k: metrics[k] for k in sorted(metrics) if k.count("/") == 1}}
    if "evaluation" in metrics:
        ev = metrics["evaluation"]
        success = {m: s["success_rate"] for m, s in ev["methods"].items()}
        summary["evaluation"] = {"dir": ev["dir"], "success_rate": success, "targets": ev["targets"]}
    summary = json_safe(summary)
    print(json.dumps(summary))
    return metrics.get(SWEEP_METRIC, float("nan"))
