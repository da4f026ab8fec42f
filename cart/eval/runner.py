"""Closed-loop trials of several methods over several scenarios, in parallel and resumable.

A scenario is (terrain, difficulty). Trial ``i`` of every method and scenario uses the
same course (``cart.eval.eval_config.trial_seeds``), so methods drive identical courses.
Each finished trial is appended to the directory's record at once
(``cart.eval.trial_store``); rows come back in a fixed order whatever the worker count.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf
from tqdm import tqdm

from cart.eval.checkpoints import load_checkpoint
from cart.eval.closed_loop import run_trial
from cart.eval.eval_config import (
    TrialKey,
    checkpoint_for,
    scenario_config,
    scenarios,
    state_noise,
    trial_seeds,
    validate_eval,
)
from cart.eval.policies import MODEL_BASED, look_commands, make_policy, selection_rule
from cart.eval.trial_store import TRIALS_FILE, check_directory, fingerprint, load_done, model_digests
from cart.parallel import spawn_imap
from cart.sim.trial_recording import recording_path
from cart.tss import build_library


def run_one(cfg: DictConfig, key: TrialKey, model=None, out_dir: Path | None = None) -> dict:
    """One trial of ``key`` (``model``: a live CARTModule, else the method's checkpoint); with
    ``record`` set and ``out_dir`` given, recorded to ``out_dir/recordings/``."""
    scn = scenario_config(cfg, key.terrain, key.difficulty)
    library = build_library(OmegaConf.to_object(scn.tss))
    if model is None and key.method in MODEL_BASED:
        model = load_checkpoint(checkpoint_for(cfg, key.method), scn)
    policy = make_policy(key.method, library, model, float(cfg.eval.conservative_alpha), *state_noise(cfg),
                         rule=selection_rule(cfg.eval), look_table=look_commands(cfg.eval))
    row = run_trial(scn, library, policy, trial_seeds(scn, key.trial), int(cfg.eval.max_decisions),
                    warmup=int(cfg.data.warmup_decisions),
                    distance_horizon=float(cfg.eval.distance_horizon),
                    record_to=None if out_dir is None else recording_path(str(cfg.record), out_dir, key.name),
                    video_to=out_dir / "videos" / f"{key.name}.mp4" if out_dir is not None and cfg.video else None)
    row.update(terrain=key.terrain, trial=key.trial)
    return row


def _worker_init() -> None:
    import torch

    torch.set_num_threads(1)  # one process per core already


def _run_task(args: tuple[DictConfig, TrialKey, Path]) -> tuple[TrialKey, dict]:
    cfg, key, out_dir = args
    return key, run_one(cfg, key, out_dir=out_dir)


def run_trials(cfg: DictConfig, out_dir: Path, progress: bool = True) -> list[dict]:
    """Every (scenario, method, trial) of ``cfg.eval``, resuming from ``out_dir``; rows in a fixed order."""
    validate_eval(cfg)
    check_directory(cfg, out_dir)
    keys = [TrialKey(t, d, m, i) for t, d in scenarios(cfg) for m in cfg.eval.methods
            for i in range(int(cfg.eval.trials))]
    return resume_trials(cfg, out_dir, keys, _run_task, lambda key: (cfg, key, out_dir), int(cfg.eval.workers),
                         progress)


def resume_trials(cfg: DictConfig, out_dir: Path, keys: list[TrialKey],
                  task: Callable[[Any], tuple[TrialKey, dict]], task_args: Callable[[TrialKey], Any],
                  workers: int, progress: bool = True, desc: str = "evaluating") -> list[dict]:
    """The rows of ``keys`` in their order: those ``out_dir`` holds for this config (and these
    checkpoints) read back, the others run by ``task(task_args(key))`` (picklable, it returns
    ``(key, row)``) in ``workers`` processes, each appended to the record as it finishes."""
    models = model_digests(cfg)
    done = load_done(out_dir, fingerprint(cfg), models)
    todo = [k for k in keys if k not in done]
    with open(out_dir / TRIALS_FILE, "a") as sink, \
            tqdm(total=len(keys), initial=len(keys) - len(todo), unit="trial", desc=desc,
                 disable=not progress) as bar:
        for key, row in spawn_imap(task, [task_args(k) for k in todo], workers, ordered=False,
                                   initializer=_worker_init):
            done[key] = row
            sink.write(json.dumps({"model": models.get(key.method), "row": row}) + "\n")
            sink.flush()
            bar.update()
    return [done[k] for k in keys]
