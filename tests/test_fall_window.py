"""Fall-window data: only the decisions just before the behaviour falls are labelled."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import compose
from omegaconf import OmegaConf

from cart.data import generation
from cart.data.collect import episode_seeds, nominal_chooser, run_episode, run_fall_window
from cart.data.datamodule import CartDataModule
from cart.data.generation import dataset_spec, fall_data_config, generate
from cart.errors import ConfigError
from cart.tss import build_library

# hard4 at difficulty 0.8: the nominal command falls on most courses within 100 decisions
FALLING = ["robot=anymal", "terrain=hard4", "tss.alphas=[0.6,1.0]", "tss.dhs=[-0.04,0.0,0.04]", "tss.seq_len=2",
           "data.difficulty_range=[0.8,0.8]", "data.max_decisions=100", "data.shard_size=3", "data.workers=1",
           "task.image_height=24", "task.image_width=32"]


def _first_falling_episode(cfg, library, data) -> tuple[int, int]:
    """(episode, decisions it executed) of the first episode the nominal command falls in."""
    for episode in range(10):
        run = run_episode(cfg, library, episode_seeds(data, 0, episode), data.max_decisions,
                          nominal_chooser(library.nominal_index), label=False, observe=False)
        if run.fell:
            return episode, run.decisions
    pytest.fail("the nominal command fell in none of 10 hard4 courses at difficulty 0.8")


def test_fall_window_labels_the_last_decisions_up_to_the_fall():
    cfg = compose("generate", *FALLING)
    library = build_library(OmegaConf.to_object(cfg.tss))
    data = OmegaConf.to_object(cfg.data)
    episode, decisions = _first_falling_episode(cfg, library, data)
    samples = run_fall_window(cfg, library, lambda: episode_seeds(data, 0, episode), 3, 10,
                              nominal_chooser(library.nominal_index))
    assert [s["step"] for s in samples] == list(range(decisions - 3, decisions))  # ends with the falling one
    assert all(s["executed"] == library.nominal_index for s in samples)
    assert all(s["costs"].shape == (library.size,) and "rgb" in s for s in samples)  # observed and labelled
    # the states are critical: the nominal candidate falls in at least one of the labelled horizons
    assert any(bool(s["fell"][library.nominal_index]) for s in samples)
    # a budget smaller than the window keeps the decisions nearest the fall
    last = run_fall_window(cfg, library, lambda: episode_seeds(data, 0, episode), 3, 1,
                           nominal_chooser(library.nominal_index))
    assert [s["step"] for s in last] == [decisions - 1]
    np.testing.assert_array_equal(last[0]["costs"], samples[-1]["costs"])  # the same state, relabelled alike


def test_an_episode_without_a_fall_yields_nothing_and_a_config_without_falls_is_refused(tmp_path, monkeypatch):
    cfg = compose("generate", *FALLING, "terrain=flat", "data.max_decisions=2", "data.fall_window=2",
                  "data.num_samples=3", f"data.dir={tmp_path / 'falls'}")
    library = build_library(OmegaConf.to_object(cfg.tss))
    data = OmegaConf.to_object(cfg.data)
    assert run_fall_window(cfg, library, lambda: episode_seeds(data, 0, 0), 2, 10,
                           nominal_chooser(library.nominal_index)) == []
    monkeypatch.setattr(generation, "MAX_EPISODES_WITHOUT_FALL", 3)
    with pytest.raises(ConfigError, match=r"data.fall_window=2: the behaviour fell in none of 3 episodes"):
        generate(cfg, progress=False)


def test_fall_window_is_in_the_hash_only_when_set():
    cfg = compose("train", *FALLING)
    library = build_library(OmegaConf.to_object(cfg.tss))
    assert "fall_window" not in dataset_spec(cfg, library)["data"]  # every earlier dataset keeps its hash
    cfg.falls.samples, cfg.falls.window = 6, 2
    falls = fall_data_config(cfg)
    assert falls.data.fall_window == 2 and falls.data.num_samples == 6
    assert dataset_spec(falls, library)["data"]["fall_window"] == 2
    assert list(falls.data.difficulty_range) == list(cfg.falls.difficulty_range)
    assert falls.data.max_decisions == cfg.falls.max_decisions


def test_fall_window_dataset_generates_resumably_and_loads_beside_another(tmp_path):
    cfg = compose("generate", *FALLING, "data.fall_window=2", "data.num_samples=6", f"data.dir={tmp_path / 'f'}")
    summary = generate(cfg, progress=False)
    assert summary["samples"] == 6 and summary["manifest_sha256"]
    again = generate(cfg, progress=False)  # every shard verifies: nothing is relabelled
    assert again["manifest_sha256"] == summary["manifest_sha256"]
    other = compose("generate", *FALLING, "data.max_decisions=3", "data.num_samples=6", f"data.dir={tmp_path / 'b'}")
    base = generate(other, progress=False)
    dm = CartDataModule([base["dir"], summary["dir"]], batch_size=4, val_fraction=0.34)
    dm.setup()
    assert len(dm.train_set) + len(dm.val_set) == 12  # both directories (so few episodes: test is validation)
