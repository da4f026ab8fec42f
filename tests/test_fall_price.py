# ruff: noqa: I001  (cart must be imported before mujoco)
"""The decision-time fall price (``eval.fall_cost``): it changes what the rule chooses, overrides
the model's own price, and a price stored with a selection is read back and checked."""

from __future__ import annotations

import cart  # noqa: F401

import shutil

import pytest
import torch

from cart.eval.policies import applied_rule, make_policy, selection_rule
from cart.modules.model_io import CheckpointError, load_model, set_selection
from cart.modules.selection import select
from cart.tss.library import build_library

from conftest import compose, observation_batch_for


def test_the_price_of_a_predicted_fall_changes_the_choice(trained_checkpoint):
    model, card = load_model(trained_checkpoint)
    with torch.no_grad():
        context = model.context(observation_batch_for(card, 64))
        out = model.predict(context)
        by_price = {c: model.choose(context, 0.0, fall_cost=c)[0] for c in (0.0, 1e4)}
        own = model.choose(context, 0.0)[0]
    for price, chosen in by_price.items():  # the override is the rule's fall cost, exactly
        assert torch.equal(chosen, select(out, model.nominal_index, 0.0, price))
    assert torch.equal(own, select(out, model.nominal_index, 0.0, model.fall_cost))  # unset: the model's own
    assert not torch.equal(by_price[0.0], by_price[1e4])  # a high price picks the least risky, not the cheapest
    fall_prob = torch.sigmoid(out["fall_logit"])
    assert torch.all(fall_prob.gather(-1, by_price[1e4][:, None]) <= fall_prob[:, model.nominal_index:][:, :1] + 1e-6)


def test_the_evaluation_passes_the_price_to_the_policy(trained_checkpoint):
    model, _ = load_model(trained_checkpoint)
    cfg = compose("evaluate")
    assert selection_rule(cfg.eval).fall_cost is None  # unset: the model's own price
    assert applied_rule(model, cfg.eval).fall_cost == model.fall_cost
    cfg.eval.fall_cost = 20.0
    rule = selection_rule(cfg.eval)
    assert rule.fall_cost == 20.0 and applied_rule(model, cfg.eval).fall_cost == 20.0
    library = build_library(cfg.tss)
    assert make_policy("cart", library, model, rule=rule).rule.fall_cost == 20.0


def test_a_stored_price_is_the_models_own_and_a_bad_one_is_refused(tmp_path, trained_checkpoint):
    ckpt = tmp_path / "model.pt"
    shutil.copy(trained_checkpoint, ckpt)
    set_selection(ckpt, {"margin": 0.0, "hold": False, "fall_cost": 12.5})
    assert load_model(ckpt)[0].fall_cost == 12.5
    set_selection(ckpt, {"margin": 0.0, "hold": False, "fall_cost": -1})
    with pytest.raises(CheckpointError, match=r"card.selection.fall_cost=-1 must be a number >= 0"):
        load_model(ckpt)
