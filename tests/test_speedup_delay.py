# ruff: noqa: I001  (cart must be imported before mujoco)
"""The speed-up delay (``eval.speedup_after``): CART applies a faster command only once the model
has chosen a faster one on n decisions in a row, slows down at once, and the delay is keyed,
passed, stored and read back like the rest of the selection rule."""

from __future__ import annotations

import cart  # noqa: F401

import shutil

import numpy as np
import pytest
import torch
from omegaconf import OmegaConf

import cart.eval.policies as policies
from cart.config.schema import TssConfig
from cart.eval.policies import CartPolicy, applied_rule, constant_candidate, make_policy, selection_rule
from cart.modules.model_io import CheckpointError, load_model, set_selection
from cart.tss import build_library

from conftest import compose

LIBRARY = build_library(OmegaConf.to_object(OmegaConf.structured(TssConfig)))
SEQS = torch.from_numpy(LIBRARY.sequences)


class Scripted(torch.nn.Module):
    """Chooses the constant candidate of the next alpha in ``script`` at dh 0, one per decision."""

    def __init__(self, script: list[float]) -> None:
        super().__init__()
        self.register_buffer("sequences", SEQS)
        self.nominal_index, self.margin, self.fall_cost = LIBRARY.nominal_index, 0.0, 5.0
        self.hold, self.speedup_after = False, 1
        self.script, self.w = list(script), torch.nn.Parameter(torch.zeros(1))

    @property
    def device(self):
        return self.w.device

    def context(self, batch, mask_exteroception=False):
        return torch.zeros(1, 4)

    def choose(self, context, margin=None, keep=None, gate=None, fall_cost=None):
        k = constant_candidate(self.sequences, self.script.pop(0), 0.0)
        return torch.tensor([k]), {"score": torch.zeros(1, len(self.sequences))}


class Episode:
    def observe(self):
        return {}


def drive(policy: CartPolicy, decisions: int, episode: Episode | None = None) -> list[float]:
    episode, rng = episode or Episode(), np.random.default_rng(0)
    return [round(policy.choose(episode, rng, False)[0], 2) for _ in range(decisions)]


@pytest.fixture(autouse=True)
def _no_observation(monkeypatch):
    monkeypatch.setattr(policies, "observation_batch", lambda obs: {})


def test_a_faster_command_waits_for_n_choices_in_a_row_and_slowing_down_is_at_once():
    script = [0.6, 0.8, 0.6, 0.8, 0.8, 1.0, 0.6]
    assert drive(CartPolicy(Scripted(script)), 7) == script  # delay 1: the paper's rule, every choice applies
    # delay 2: 0.6 at once; a lone 0.8 is ignored; 0.8 twice applies on the second; 1.0 once is ignored
    assert drive(CartPolicy(Scripted(script), speedup_after=2), 7) == [0.6, 0.6, 0.6, 0.6, 0.8, 0.8, 0.6]
    # delay 3: 0.8, 0.8, 1.0 are three faster choices in a row; the third applies, as chosen
    assert drive(CartPolicy(Scripted(script), speedup_after=3), 7) == [0.6, 0.6, 0.6, 0.6, 0.6, 1.0, 0.6]


def test_the_delay_restarts_with_each_episode_from_the_nominal_command():
    nominal_alpha = float(SEQS[LIBRARY.nominal_index, 0, 0])
    faster = round(nominal_alpha + 0.2, 2)
    policy = CartPolicy(Scripted([0.6, 0.8, faster, faster]), speedup_after=2)
    assert drive(policy, 2) == [0.6, 0.6]
    # a new episode starts from the nominal: one faster choice waits, the second applies
    assert drive(policy, 2, Episode()) == [nominal_alpha, faster]


def test_the_evaluation_passes_the_delay_and_the_model_stores_its_own(tmp_path, trained_checkpoint):
    model, _ = load_model(trained_checkpoint)
    assert model.speedup_after == 1  # unset in the card: at once
    cfg = compose("evaluate")
    assert selection_rule(cfg.eval)["speedup_after"] is None and applied_rule(model, cfg.eval)["speedup_after"] == 1
    cfg.eval.speedup_after = 3
    assert make_policy("cart", LIBRARY, model, **selection_rule(cfg.eval)).speedup_after == 3
    ckpt = tmp_path / "model.pt"
    shutil.copy(trained_checkpoint, ckpt)
    set_selection(ckpt, {"margin": 0.0, "hold": False, "speedup_after": 2})
    stored = load_model(ckpt)[0]
    assert stored.speedup_after == 2 and CartPolicy(stored).speedup_after == 2
    set_selection(ckpt, {"margin": 0.0, "hold": False, "speedup_after": 0})
    with pytest.raises(CheckpointError, match=r"card.selection.speedup_after=0 must be a whole number >= 1"):
        load_model(ckpt)
