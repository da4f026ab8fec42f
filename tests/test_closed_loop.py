"""Closed-loop trials (groundwork of the evaluation issue): every method drives an episode."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import torch
from conftest import ROOT, compose
from omegaconf import OmegaConf

from cart.data.collect import episode_seeds
from cart.errors import ConfigError
from cart.eval.closed_loop import run_trial
from cart.eval.policies import make_policy
from cart.train import build_model, save_model
from cart.tss import build_library

TINY = ["terrain=rough", "tss.alphas=[0.6,0.8,1.0,1.2]", "tss.dhs=[-0.04,0.0,0.04]", "tss.seq_len=1",
        "task.image_height=24", "task.image_width=32"]


def _setup(*overrides: str):
    cfg = compose("train", *TINY, *overrides)
    return cfg, build_library(OmegaConf.to_object(cfg.tss)), OmegaConf.to_object(cfg.data)


@pytest.mark.parametrize("method", ["nominal", "conservative", "random", "oracle", "cart"])
def test_each_method_runs_an_episode(method):
    cfg, library, data = _setup()
    model = build_model(cfg, library) if method == "cart" else None
    out = run_trial(cfg, library, make_policy(method, library, model), episode_seeds(data, 99, 0), max_decisions=3,
                    blind_schedule=[False, True, False])
    assert out["method"] == method and out["decisions"] == 3
    assert np.isfinite(out["cost"]) and out["time"] > 1.0 and out["distance"] > 0.0
    assert len(out["alpha_profile"]) == 3
    if method == "conservative":
        assert set(out["alpha_profile"]) == {0.6}


def test_oracle_cost_is_no_higher_than_any_other_method_on_the_same_seeds():
    cfg, library, data = _setup()
    seeds = [episode_seeds(data, 99, i) for i in range(3)]
    means = {}
    for method in ("oracle", "nominal", "conservative", "random"):
        policy = make_policy(method, library)
        means[method] = np.mean([run_trial(cfg, library, policy, episode_seeds(data, 99, i), 5)["cost"]
                                 for i in range(len(seeds))])
    assert all(means["oracle"] <= v + 1e-9 for v in means.values()), means


def test_unknown_method_and_missing_model_are_clear_errors():
    cfg, library, _ = _setup()
    with pytest.raises(ConfigError, match="eval.methods"):
        make_policy("teleport", library)
    with pytest.raises(ConfigError, match="ckpt"):
        make_policy("cart", library)


def _evaluate(tmp_path, *overrides: str):
    return subprocess.run([sys.executable, "-m", "cart.evaluate", *TINY, "eval.trials=2", "eval.max_decisions=4",
                           "eval.workers=2", f"hydra.run.dir={tmp_path / 'eval'}", *overrides], cwd=ROOT,
                          capture_output=True, text=True, timeout=600)


def test_evaluate_cli_writes_report_and_json_line(tmp_path):
    cfg, library, _ = _setup()
    ckpt = tmp_path / "model.pt"
    # The parts of a training config that a checkpoint needs (the rest refers to Hydra's run).
    save_model(ckpt, build_model(cfg, library), OmegaConf.masked_copy(cfg, ["model", "tss", "seed", "robot"]), {})
    result = _evaluate(tmp_path, f"ckpt={ckpt}", "eval.methods=[nominal,oracle,cart]")
    assert result.returncode == 0, result.stderr[-3000:]
    out = json.loads(result.stdout.strip().splitlines()[-1])
    assert set(out["methods"]) == {"nominal", "oracle", "cart"}
    assert set(out["avg_improvement"]) == {"nominal", "mean"}
    for name in ("results.csv", "summary.md", "angular_rate_variance.png", "command_profile.png"):
        assert (tmp_path / "eval" / name).stat().st_size > 0
    assert (tmp_path / "eval" / "results.csv").read_text().count("\n") == 1 + 2 * 3
    assert torch.load(ckpt, weights_only=True)["config"]["tss"]["seq_len"] == 1


@pytest.mark.parametrize(("overrides", "needle"), [
    (["eval.methods=[teleport]"], "eval.methods"),
    (["eval.trials=0"], "eval.trials"),
    (["eval.methods=[cart]"], "ckpt"),
    (["eval.methods=[cart]", "ckpt=/nonexistent/model.pt"], "ckpt"),
])
def test_evaluate_bad_input_is_one_clear_error(tmp_path, overrides, needle):
    result = _evaluate(tmp_path, *overrides)
    assert result.returncode != 0 and needle in result.stderr and "Traceback" not in result.stderr


def test_corrupt_checkpoint_is_a_clear_error(tmp_path):
    bad = tmp_path / "model.pt"
    bad.write_bytes(b"not a checkpoint")
    result = _evaluate(tmp_path, "eval.methods=[cart]", f"ckpt={bad}")
    assert result.returncode != 0 and "ckpt" in result.stderr and "Traceback" not in result.stderr
