"""Closed-loop trials (groundwork of the evaluation issue): every method drives an episode."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import compose
from omegaconf import OmegaConf

from cart.data.collect import episode_seeds
from cart.errors import ConfigError
from cart.eval.closed_loop import run_trial
from cart.eval.policies import make_policy
from cart.train import build_model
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
