"""``python -m cart.evaluate ckpt=PATH robot=anymal terrain=rough difficulty=0.8 eval.trials=20
eval.methods=[nominal,cart,oracle]``: closed-loop trials of each method on the same seeds
(disjoint from training), in parallel processes; writes results.csv, summary.md and plots
into the run directory and prints one JSON line."""

from __future__ import annotations

import csv
import json
import multiprocessing as mp
from pathlib import Path

import hydra
import numpy as np
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf
from tqdm import tqdm

import cart.config.store  # noqa: F401  (registers the config schemas)
from cart.config.paths import CONF_DIR
from cart.config.validate import validate_world
from cart.data.collect import EpisodeSeeds
from cart.errors import ConfigError, report_errors
from cart.eval.closed_loop import run_trial
from cart.eval.policies import MODEL_BASED, MODEL_FREE, make_policy
from cart.eval.report import improvements, plot_profile, plot_rate_variance, summarise, write_markdown
from cart.tss import build_library

_models: dict = {}


def _validate(cfg: DictConfig) -> None:
    validate_world(cfg)
    if cfg.eval.trials <= 0:
        raise ConfigError(f"eval.trials={cfg.eval.trials}: must be >= 1")
    if not cfg.eval.methods:
        raise ConfigError("eval.methods: empty; allowed: " + ", ".join(MODEL_FREE + MODEL_BASED))
    for m in cfg.eval.methods:
        if m not in MODEL_FREE + MODEL_BASED:
            raise ConfigError(f"eval.methods: unknown method {m!r}; allowed: {', '.join(MODEL_FREE + MODEL_BASED)}")
    if any(m in MODEL_BASED for m in cfg.eval.methods):
        if not cfg.ckpt:
            raise ConfigError("ckpt: required by " + ", ".join(m for m in cfg.eval.methods if m in MODEL_BASED))
        _load(cfg.ckpt)  # fail now, with a clear message, rather than in every worker


def _load(path: str):
    from cart.train import load_model  # the training stack is only needed for model-based methods

    if path not in _models:
        try:
            _models[path] = load_model(path)[0]
        except ConfigError:
            raise
        except Exception as err:  # torch raises assorted types for a damaged file
            raise ConfigError(f"ckpt: cannot load {path}: {type(err).__name__}: {err}") from err
    return _models[path]


def trial_seeds(cfg: DictConfig, trial: int) -> EpisodeSeeds:
    """The same course and random stream for every method: trial i is seed seed_offset + i."""
    base = int(cfg.eval.seed_offset) + trial
    return EpisodeSeeds(base, float(cfg.difficulty), np.random.default_rng(base))


def _run(args: tuple[DictConfig, str, int]) -> dict:
    cfg, method, trial = args
    library = build_library(OmegaConf.to_object(cfg.tss))
    model = _load(cfg.ckpt) if method in MODEL_BASED else None
    policy = make_policy(method, library, model, float(cfg.eval.conservative_alpha))
    row = run_trial(cfg, library, policy, trial_seeds(cfg, trial), int(cfg.eval.max_decisions))
    row["trial"] = trial
    return row


def evaluate(cfg: DictConfig, out_dir: Path, progress: bool = True) -> dict:
    _validate(cfg)
    tasks = [(cfg, m, i) for i in range(int(cfg.eval.trials)) for m in cfg.eval.methods]
    rows: list[dict] = []
    with tqdm(total=len(tasks), unit="trial", desc="evaluating", disable=not progress) as bar:
        if int(cfg.eval.workers) > 1:
            with mp.get_context("spawn").Pool(int(cfg.eval.workers)) as pool:
                for row in pool.imap(_run, tasks):
                    rows.append(row)
                    bar.update()
        else:
            for t in tasks:
                rows.append(_run(t))
                bar.update()
    out_dir.mkdir(parents=True, exist_ok=True)
    scalar = [k for k, v in rows[0].items() if not isinstance(v, list)]
    with open(out_dir / "results.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=scalar)
        writer.writeheader()
        writer.writerows({k: r[k] for k in scalar} for r in rows)
    (out_dir / "profiles.json").write_text(json.dumps(
        [{k: r[k] for k in ("method", "trial", "alpha_profile", "dh_profile")} for r in rows]))
    summary = summarise(rows, n_boot=int(cfg.eval.bootstrap))
    scenario = f"{cfg.robot.name} on {cfg.terrain.name}, difficulty {cfg.difficulty}"
    write_markdown(out_dir / "summary.md", summary, scenario)
    plot_rate_variance(out_dir / "angular_rate_variance.png", summary)
    first = next((r for r in rows if r["method"] == "cart"), rows[0])
    plot_profile(out_dir / "command_profile.png", first, float(cfg.tss.decision_dt))
    return {"methods": {m: {k: s[k] for k in ("success_rate", "time", "angular_rate_var", "cost")}
                        for m, s in summary.items()},
            "avg_improvement": improvements(summary), "dir": str(out_dir)}


def _json_safe(obj):
    """NaN (e.g. no successful trial to time) becomes null, so the line is strict JSON."""
    if isinstance(obj, dict):
        return {k: _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, float) and not np.isfinite(obj):
        return None
    return obj


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="evaluate")
@report_errors
def main(cfg: DictConfig) -> None:
    print(json.dumps(_json_safe(evaluate(cfg, Path(HydraConfig.get().runtime.output_dir)))))


if __name__ == "__main__":
    main()
