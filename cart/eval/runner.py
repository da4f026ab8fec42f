"""Closed-loop trials of several methods over several scenarios: parallel and resumable.

A scenario is (terrain, difficulty). Trial ``i`` of every method and scenario uses seed
``eval.seed_offset + i`` (disjoint from the training shards), so methods drive the same
courses. Each finished trial is appended to ``trials.jsonl`` at once; a rerun into the
same directory skips what is there, so an interrupted evaluation resumes and the rows
are the same whatever the worker count or order; a rerun with another checkpoint reruns
only the model-based methods (each line records the checkpoint's sha256).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from omegaconf import DictConfig, OmegaConf
from tqdm import tqdm

from cart.config.groups import load_option
from cart.data.collect import EpisodeSeeds
from cart.errors import ConfigError
from cart.eval.closed_loop import run_trial
from cart.eval.policies import MODEL_BASED, MODEL_FREE, make_policy
from cart.modules.model_io import check_compatible, load_model
from cart.parallel import spawn_imap
from cart.sim.state_noise import StateNoise
from cart.tss import build_library

TRIALS_FILE = "trials.jsonl"
FINGERPRINT_FILE = "evaluation.json"
# eval keys that choose which trials run or how they are summarised, not what a trial does
_SELECTION_KEYS = ("trials", "methods", "terrains", "difficulties", "workers", "bootstrap", "checkpoints", "margin",
                   "noise")


@dataclass(frozen=True)
class TrialKey:
    terrain: str
    difficulty: float
    method: str
    trial: int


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


def validate_eval(cfg: DictConfig) -> None:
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
    if cfg.eval.margin is not None and cfg.eval.margin < 0:
        raise ConfigError(f"eval.margin={cfg.eval.margin}: must be >= 0 (J units) or null (the checkpoint's)")
    if cfg.eval.max_decisions <= 0:
        raise ConfigError(f"eval.max_decisions={cfg.eval.max_decisions}: must be >= 1")
    for d in cfg.eval.difficulties or []:
        if not 0.0 <= d <= 1.0:
            raise ConfigError(f"eval.difficulties: {d} is outside [0, 1]")
    for terrain, _ in scenarios(cfg):
        if terrain != cfg.terrain.name:
            load_option("terrain", terrain, "eval.terrains")
    missing = [m for m in cfg.eval.methods if m in MODEL_BASED and not checkpoint_for(cfg, m)]
    if missing:
        raise ConfigError(f"ckpt: required by {', '.join(missing)} (or eval.checkpoints.<method>=PATH)")
    for m in cfg.eval.methods:
        if m in MODEL_BASED:
            load_checkpoint(checkpoint_for(cfg, m), cfg)  # fail now, clearly, rather than in every worker


_models: dict = {}


def load_checkpoint(path: str, cfg: DictConfig | None = None):
    """The model in ``path`` (cached per process); with ``cfg``, refused unless it was trained
    for this world (robot, observation sizes, TSS library)."""
    if path not in _models:
        _models[path] = load_model(path)
    model, card = _models[path]
    if cfg is not None:
        check_compatible(card, str(cfg.robot.name), build_library(OmegaConf.to_object(cfg.tss)),
                         [int(cfg.task.image_height), int(cfg.task.image_width)],
                         int(cfg.task.scan_rows) * int(cfg.task.scan_cols), int(cfg.task.proprio_window), path)
    return model


def course_seeds(seed: int, difficulty: float) -> EpisodeSeeds:
    """One integer seeds both the course and the policy's random stream."""
    return EpisodeSeeds(seed, float(difficulty), np.random.default_rng(seed))


def trial_seeds(cfg: DictConfig, trial: int) -> EpisodeSeeds:
    """The same course and random stream for every method: trial i of the split's seed set."""
    return course_seeds(split_offset(cfg) + trial, float(cfg.difficulty))


SPLITS = ("test", "validation")


def split_offset(cfg: DictConfig) -> int:
    """First course seed of ``eval.split``: test and validation seeds never overlap (validated)."""
    return int(cfg.eval.seed_offset if cfg.eval.split == "test" else cfg.eval.validation_seed_offset)


def run_one(cfg: DictConfig, key: TrialKey, model=None) -> dict:
    """One trial of ``key`` (``model``: a live CARTModule, else the method's checkpoint)."""
    scn = scenario_config(cfg, key.terrain, key.difficulty)
    library = build_library(OmegaConf.to_object(scn.tss))
    if model is None and key.method in MODEL_BASED:
        model = load_checkpoint(checkpoint_for(cfg, key.method), scn)
    margin = None if cfg.eval.margin is None else float(cfg.eval.margin)
    policy = make_policy(key.method, library, model, float(cfg.eval.conservative_alpha), *state_noise(cfg),
                         margin=margin)
    row = run_trial(scn, library, policy, trial_seeds(scn, key.trial), int(cfg.eval.max_decisions),
                    warmup=int(cfg.data.warmup_decisions),
                    distance_horizon=float(cfg.eval.distance_horizon))
    row.update(terrain=key.terrain, trial=key.trial)
    return row


def _worker_init() -> None:
    import torch

    torch.set_num_threads(1)  # one process per core already


def _run_task(args: tuple[DictConfig, TrialKey]) -> tuple[TrialKey, dict]:
    cfg, key = args
    return key, run_one(cfg, key)


def fingerprint(cfg: DictConfig) -> str:
    """What makes a model-free trial's result: the config minus the trial selection."""
    spec = OmegaConf.to_container(cfg, resolve=True)
    for k in _SELECTION_KEYS:
        spec["eval"].pop(k, None)
    spec.pop("ckpt", None)
    return hashlib.sha256(json.dumps(spec, sort_keys=True).encode()).hexdigest()


def model_digests(cfg: DictConfig) -> dict[str, str]:
    """sha256 of each model-based method's checkpoint (and the margin it runs with, when
    ``eval.margin`` overrides the stored one): its trials are only reused for the same."""
    margin = "" if cfg.eval.margin is None else f":margin={float(cfg.eval.margin):g}"
    out = {m: hashlib.sha256(Path(checkpoint_for(cfg, m)).read_bytes()).hexdigest() + margin
           for m in cfg.eval.methods if m in MODEL_BASED}
    if "robust_oracle" in cfg.eval.methods:  # its trials depend on the noise, the others' do not
        noise, copies = state_noise(cfg)
        out["robust_oracle"] = f"noise:{noise.joint_vel:g},{noise.base_rate:g},{noise.base_vel:g}," \
                               f"{noise.height:g}x{copies}"
    return out


def _key_of(row: dict) -> TrialKey:
    return TrialKey(row["terrain"], float(row["difficulty"]), row["method"], int(row["trial"]))


def check_directory(cfg: DictConfig, out_dir: Path) -> None:
    """Refuse (reading only) a directory that holds another config's evaluation."""
    fp = out_dir / FINGERPRINT_FILE
    if not fp.exists():
        return
    try:
        stored = json.loads(fp.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        stored = None
    if not isinstance(stored, dict) or not isinstance(stored.get("fingerprint"), str):
        raise ConfigError(f"hydra.run.dir: {fp} is corrupt or not a CART evaluation record; "
                          "use a new directory (nothing there was changed)")
    if stored["fingerprint"] != fingerprint(cfg):
        raise ConfigError(f"hydra.run.dir: {out_dir} holds an evaluation of another config; "
                          "use a new directory (nothing there was changed)")


def _plain_row(row) -> bool:
    """A trials.jsonl row is data: its keys and the types of the ones the runner relies on."""
    def plain(v) -> bool:
        return v is None or isinstance(v, (bool, int, float, str)) or (
            isinstance(v, list) and all(plain(x) for x in v))
    return (isinstance(row, dict) and isinstance(row.get("terrain"), str) and row.get("method") in MODEL_FREE +
            MODEL_BASED and isinstance(row.get("trial"), int) and isinstance(row.get("difficulty"), (int, float))
            and all(isinstance(k, str) and plain(v) for k, v in row.items()))


def _cut_partial_line(path: Path) -> None:
    """Drop a last line cut short by a kill, so the next row starts on a line of its own."""
    blob = path.read_bytes()
    if blob and not blob.endswith(b"\n"):
        with open(path, "r+b") as f:
            f.truncate(blob.rfind(b"\n") + 1)


def load_done(out_dir: Path, digest: str, models: dict[str, str]) -> dict[TrialKey, dict]:
    """Finished trials of this config in ``out_dir`` (model-based ones only for the same
    checkpoint bytes, so a new model reuses the baselines' trials); another config's
    evaluation there is refused."""
    fp = out_dir / FINGERPRINT_FILE
    if not fp.exists():
        out_dir.mkdir(parents=True, exist_ok=True)
        fp.write_text(json.dumps({"fingerprint": digest}))
    done: dict[TrialKey, dict] = {}
    path = out_dir / TRIALS_FILE
    if path.exists():
        _cut_partial_line(path)
        for line in path.read_text().splitlines():
            try:
                entry = json.loads(line)
            except json.JSONDecodeError:
                continue  # damaged: that trial runs again
            if not isinstance(entry, dict) or not _plain_row(entry.get("row")):
                continue
            row = entry["row"]
            if entry.get("model") == models.get(row["method"]):
                done[_key_of(row)] = row
    return done


def run_trials(cfg: DictConfig, out_dir: Path, progress: bool = True) -> list[dict]:
    """Every (scenario, method, trial) of ``cfg.eval``, resuming from ``out_dir``; rows in a fixed order."""
    validate_eval(cfg)
    check_directory(cfg, out_dir)
    keys = [TrialKey(t, d, m, i) for t, d in scenarios(cfg) for m in cfg.eval.methods
            for i in range(int(cfg.eval.trials))]
    models = model_digests(cfg)
    done = load_done(out_dir, fingerprint(cfg), models)
    todo = [k for k in keys if k not in done]
    with open(out_dir / TRIALS_FILE, "a") as sink, \
            tqdm(total=len(keys), initial=len(keys) - len(todo), unit="trial", desc="evaluating",
                 disable=not progress) as bar:
        def keep(key: TrialKey, row: dict) -> None:
            done[key] = row
            sink.write(json.dumps({"model": models.get(key.method), "row": row}) + "\n")
            sink.flush()
            bar.update()

        for key, row in spawn_imap(_run_task, [(cfg, k) for k in todo], int(cfg.eval.workers), ordered=False,
                                   initializer=_worker_init):
            keep(key, row)
    return [done[k] for k in keys]
