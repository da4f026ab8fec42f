"""On-policy data aggregation (DAgger / AggreVaTe with the K-branch labeller as the expert).

Round r drives the current model (under ``aggregate.rule``, by default its own training-time
rule; a fraction ``aggregate.explore`` of decisions random) on fresh training courses (course
stream r, disjoint from the base dataset's; ``aggregate.paradox_rate``: with another share of
paradox tiles than the terrain's), labels every state it reaches with all K candidates, writes
those samples as a dataset of its own in the usual shard format (config hash, manifest,
verified resume), then fine-tunes the model on the base dataset plus every round so far.
Each round ends with closed-loop trials on the validation courses and the offline metrics,
logged to every logger with step = round.

With ``aggregate.fall_window`` > 0 a round labels only the decisions just before the model's
own falls (fall-window data, :func:`cart.data.collect.run_fall_window`), on courses drawn as
``falls.*`` says: the states where the model's choice decided a fall.

Layout (``<run>/aggregate/``): ``round_00/model.pt`` is the base model; round r >= 1 holds
``data/`` (its samples), ``model.pt``, ``validation/`` (trials) and ``round.json`` (its
metrics), written last. A round with ``round.json`` is done; a rerun after a kill resumes
at the first round without it (its labelling resumes shard by shard).
"""

from __future__ import annotations

import functools
import hashlib
import json
import multiprocessing as mp
import shutil
from pathlib import Path

import lightning as L
import numpy as np
import torch
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf, open_dict

from cart.data.datamodule import CartDataModule
from cart.data.generation import fall_window_data, generate
from cart.eval.policies import CartPolicy
from cart.eval.runner import run_trials
from cart.eval.statistics import method_summary
from cart.modules.model_io import load_model, save_model
from cart.modules.selection import SelectionRule

ROUND_FILE = "round.json"
_STREAM_BASE = 1_000  # course stream of round r: _STREAM_BASE + r (the base dataset is stream 0)


class _Given:
    """One data episode as the policy sees it: the observation its collector rendered."""

    def __init__(self) -> None:
        self.observation: dict = {}

    def observe(self) -> dict:
        return self.observation


def model_chooser(ckpt: str, explore: float, rule: dict | None = None):
    """:func:`rule_chooser` of the model in ``ckpt`` (built inside each labelling worker from the file)."""
    model, _ = load_model(ckpt)
    if mp.current_process().name != "MainProcess":
        torch.set_num_threads(1)  # one labelling process per core already
    return rule_chooser(model, explore, rule)


def rule_chooser(model, explore: float, rule: dict | None = None):
    """The executed-candidate chooser of a round: ``model``'s decision under ``rule``
    (``aggregate.rule``; unset keys: the model's own), or with probability ``explore`` a random
    candidate. The rule's state (the command applied now, a speed-up's wait) is carried through
    each episode, as in closed loop, and follows an explored command."""
    policy = CartPolicy(model, rule=SelectionRule.from_mapping(rule or {}))
    episode = {"rng": None, "view": _Given()}

    def choose(labels, rng: np.random.Generator, k: int, observation: dict | None = None) -> int:
        explore_now = rng.random() < explore  # drawn every decision: the stream never depends on the model
        pick = int(rng.integers(k))
        if rng is not episode["rng"]:  # every episode has its own behaviour stream: a new one starts the rule afresh
            episode.update(rng=rng, view=_Given())
        view = episode["view"]
        if explore_now or observation is None:
            policy.follow(view, pick)
            return pick
        view.observation = observation
        return policy.choose(view, rng, blind=False)[2]

    return choose


def round_rule(cfg: DictConfig) -> dict:
    """``aggregate.rule``'s set keys, as plain numbers (the round's dataset spec records them)."""
    given = OmegaConf.to_container(cfg.aggregate.get("rule") or {}, resolve=True)
    return {k: v for k, v in SelectionRule.from_mapping(given).as_dict().items() if v is not None}


def weights_sha(path: Path) -> str:
    """sha256 of a model's weights alone (its file also records the run directory)."""
    state = torch.load(path, map_location="cpu", weights_only=True)["state_dict"]
    h = hashlib.sha256()
    for key in sorted(state):
        h.update(key.encode())
        h.update(state[key].detach().contiguous().numpy().tobytes())
    return h.hexdigest()


def _fit(cfg: DictConfig, model, directories: list[Path], out_dir: Path, epochs: int) -> dict[str, float]:
    dm = CartDataModule([str(d) for d in directories], batch_size=cfg.data.batch_size,
                        val_fraction=cfg.data.val_fraction, num_workers=cfg.data.loader_workers,
                        split_seed=int(cfg.seed), test_fraction=cfg.data.test_fraction)
    dm.setup()
    model.class_names = {k: list(v) for k, v in dm.train_set.vocab.items()}
    trainer_cfg = cfg.trainer.copy()
    with open_dict(trainer_cfg):
        trainer_cfg.update(max_epochs=int(epochs), default_root_dir=str(out_dir), enable_progress_bar=False,
                           enable_checkpointing=False)
        trainer_cfg.pop("fast_dev_run", None)
    model.train()
    trainer: L.Trainer = instantiate(trainer_cfg, logger=False, callbacks=[])
    trainer.fit(model, datamodule=dm)
    metrics = {}
    for run in (trainer.validate, trainer.test):  # val: the round's model choice; test: episodes no choice saw
        done = run(model, datamodule=dm, verbose=False)
        metrics.update({k: float(v) for k, v in (done[0] if done else {}).items()})
    return metrics


def _validation(cfg: DictConfig, ckpt: Path, out_dir: Path) -> dict[str, float]:
    """Closed-loop success, rate variance and cost of cart and nominal on validation courses."""
    if int(cfg.aggregate.val_trials) == 0:
        return {}
    run = cfg.copy()
    with open_dict(run):
        run.ckpt = str(ckpt)
        run.eval.update(split="validation", methods=["nominal", "cart"], trials=int(cfg.aggregate.val_trials))
    rows = run_trials(run, out_dir, progress=False)
    summary = method_summary(rows, n_boot=1)
    return {f"closed_loop/{k}/{m}": float(s[k]) for m, s in summary.items()
            for k in ("success_rate", "angular_rate_var", "cost")}


def round_data_config(cfg: DictConfig, data_dir: Path) -> DictConfig:
    """The config a round labels its samples under: ``aggregate.samples`` into ``data_dir``, on
    courses with ``aggregate.paradox_rate`` where set (part of the terrain, so of the dataset's
    hash), fall-window data with ``aggregate.fall_window``."""
    round_cfg = cfg.copy()
    with open_dict(round_cfg):
        round_cfg.data.update(dir=str(data_dir), num_samples=int(cfg.aggregate.samples), num_jobs=1, job=0)
        if cfg.aggregate.get("paradox_rate") is not None:
            round_cfg.terrain.paradox_rate = float(cfg.aggregate.paradox_rate)
        if int(cfg.aggregate.fall_window):  # the model's own falls, on the fall-window courses (falls.*)
            round_cfg.data.update(fall_window_data(cfg, cfg.aggregate.fall_window))
    return round_cfg


def run_rounds(cfg: DictConfig, base_model: Path, base_data: list[Path], run_dir: Path, loggers: list) -> Path:
    """Every round of ``cfg.aggregate`` from the base model (trained on the ``base_data``
    directories); returns the last round's model.pt."""
    root = run_dir / "aggregate"
    first = root / "round_00" / "model.pt"
    if not first.exists():
        first.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(base_model, first)
    current, directories = first, list(base_data)
    rule = round_rule(cfg)
    for r in range(1, int(cfg.aggregate.rounds) + 1):
        rdir = root / f"round_{r:02d}"
        data_dir = rdir / "data"
        if (rdir / ROUND_FILE).exists():
            current, directories = rdir / "model.pt", [*directories, data_dir]
            continue
        round_cfg = round_data_config(cfg, data_dir)
        behaviour = {"round": r, "model_weights_sha256": weights_sha(current), "explore": float(cfg.aggregate.explore),
                     **({"rule": rule} if rule else {})}  # no key without a rule: earlier rounds' hashes stand
        summary = generate(round_cfg, behaviour=functools.partial(model_chooser, str(current),
                                                                  float(cfg.aggregate.explore), rule),
                           stream=_STREAM_BASE + r, extra_spec={"aggregation": behaviour})
        directories = [*directories, Path(summary["dir"])]
        model, _ = load_model(current)
        offline = _fit(cfg, model, directories, rdir, int(cfg.aggregate.epochs))
        save_model(rdir / "model.pt", model, OmegaConf.to_container(cfg, resolve=True), offline)
        metrics = {"aggregate/samples": float(sum(json.loads((Path(d) / "manifest.json").read_text())["samples"]
                                                  for d in directories)),
                   **{f"aggregate/{k}": v for k, v in offline.items()},
                   **{f"aggregate/{k}": v for k, v in _validation(cfg, rdir / "model.pt", rdir / "validation").items()}}
        for logger in loggers:
            logger.log_metrics(metrics, step=r)
            logger.save()  # file loggers buffer; a round's line is on disk when the round is
        (rdir / ROUND_FILE).write_text(json.dumps({"round": r, **metrics}, indent=2, sort_keys=True))
        current = rdir / "model.pt"
    return current
