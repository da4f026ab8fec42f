# ruff: noqa: I001  (cart must be imported before mujoco)
"""Rules on how CART's command may change from the one applied now: the speed-up delay
(``eval.speedup_after``: a faster command applies only once the model has chosen a faster one on
n decisions in a row), the speed-up cost (``eval.speedup_cost``: a faster command must promise
that many J more; both slow down at once) and the alpha step limit (``eval.max_alpha_step``: the
best candidate within reach). Each is keyed, passed, stored and read back like the rest of the
selection rule."""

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
from cart.eval.trial_store import rule_key
from cart.modules.model_io import CheckpointError, load_model, set_selection
from cart.errors import ConfigError
from cart.modules.selection import SelectionRule
from cart.tss import build_library

from conftest import ScriptedModel, compose

LIBRARY = build_library(OmegaConf.to_object(OmegaConf.structured(TssConfig)))
SEQS = torch.from_numpy(LIBRARY.sequences)


class Scripted(ScriptedModel):
    """Chooses the constant candidate of the next alpha in ``script`` at dh 0, one per decision."""

    def __init__(self, script: list) -> None:
        super().__init__(SEQS, LIBRARY.nominal_index)
        self.script = list(script)

    def predict(self, context):
        a = torch.zeros(1, len(self.sequences))  # the scripted candidate 1 J cheaper than every other
        a[0, constant_candidate(self.sequences, self.script.pop(0), 0.0)] = -1.0
        return {"score": -a, "advantage": a - a[0, self.nominal_index], "fall_logit": torch.full_like(a, -10.0)}


class Predicting(Scripted):
    """Predicts, per decision, the expected cost advantage over nominal of each alpha at dh 0
    (``script``: one {alpha: J} per decision; every other candidate but the nominal costs 1 J more) and chooses by
    the project's rule."""

    def predict(self, context):
        costs = self.script.pop(0)
        a = torch.ones(1, len(self.sequences))
        a[0, self.nominal_index] = 0.0  # advantages are over the nominal command
        for alpha, cost in costs.items():
            a[0, constant_candidate(self.sequences, alpha, 0.0)] = cost
        return {"score": -a, "advantage": a, "fall_logit": torch.full_like(a, -10.0)}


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
    delay2 = CartPolicy(Scripted(script), rule=SelectionRule(speedup_after=2))
    assert drive(delay2, 7) == [0.6, 0.6, 0.6, 0.6, 0.8, 0.8, 0.6]
    # delay 3: 0.8, 0.8, 1.0 are three faster choices in a row; the third applies, as chosen
    delay3 = CartPolicy(Scripted(script), rule=SelectionRule(speedup_after=3))
    assert drive(delay3, 7) == [0.6, 0.6, 0.6, 0.6, 0.6, 1.0, 0.6]


def test_the_delay_restarts_with_each_episode_from_the_nominal_command():
    nominal_alpha = float(SEQS[LIBRARY.nominal_index, 0, 0])
    faster = round(nominal_alpha + 0.2, 2)
    policy = CartPolicy(Scripted([0.6, 0.8, faster, faster]), rule=SelectionRule(speedup_after=2))
    assert drive(policy, 2) == [0.6, 0.6]
    # a new episode starts from the nominal: one faster choice waits, the second applies
    assert drive(policy, 2, Episode()) == [nominal_alpha, faster]


def test_a_faster_command_must_promise_more_than_the_speedup_cost():
    # 0.8 first (slower than nominal: no toll); then 0.6 promises 0.01 less than 0.8 (slow down: no toll);
    # then 0.8 promises 0.01 less than 0.6 (below a 0.02 toll: stay), then 0.03 less (above it: speed up)
    script = [{0.8: -0.1, 0.6: -0.05}, {0.8: -0.1, 0.6: -0.11}, {0.8: -0.11, 0.6: -0.10},
              {0.8: -0.13, 0.6: -0.10}]
    assert drive(CartPolicy(Predicting(list(script))), 4) == [0.8, 0.6, 0.8, 0.8]  # no toll: every best
    toll = SelectionRule(speedup_cost=0.02)
    assert drive(CartPolicy(Predicting(list(script)), rule=toll), 4) == [0.8, 0.6, 0.6, 0.8]
    # the toll also weighs the nominal command when it is faster than the one applied now
    nominal = round(float(SEQS[LIBRARY.nominal_index, 0, 0]), 2)
    assert drive(CartPolicy(Predicting([{0.6: -0.01}, {0.6: 0.0}]), rule=toll), 2) == [0.6, 0.6]
    assert drive(CartPolicy(Predicting([{0.6: -0.01}, {0.6: 0.0}])), 2) == [0.6, nominal]


def test_the_step_limit_chooses_the_best_candidate_within_reach_both_ways():
    # 0.6 first (nominal 1.0 -> 0.6 is a step of 0.4: out of reach of 0.2, so 0.8, the best within reach)
    script = [{0.6: -0.2, 0.8: -0.1}, {0.6: -0.2, 0.8: -0.1}, {1.2: -0.3, 1.0: -0.2, 0.8: -0.1}]
    assert drive(CartPolicy(Predicting(list(script))), 3) == [0.6, 0.6, 1.2]  # no limit: every best
    assert drive(CartPolicy(Predicting(list(script)), rule=SelectionRule(max_alpha_step=0.2)), 3) == [0.8, 0.6, 0.8]
    assert drive(CartPolicy(Predicting(list(script)), rule=SelectionRule(max_alpha_step=0.4)), 3) == [0.6, 0.6, 1.0]


def test_a_speedup_cost_needs_a_model_that_predicts_costs():
    model = Scripted([])
    model.heads = False
    with pytest.raises(ConfigError, match=r"eval.speedup_cost: the model has no gain head"):
        CartPolicy(model, rule=SelectionRule(speedup_cost=0.02))
    assert CartPolicy(model).rule.speedup_cost == 0.0


def test_the_evaluation_passes_the_delay_and_the_model_stores_its_own(tmp_path, trained_checkpoint):
    model, _ = load_model(trained_checkpoint)
    assert model.speedup_after == 1  # unset in the card: at once
    cfg = compose("evaluate")
    assert selection_rule(cfg.eval) == SelectionRule()  # every key unset: the model's own
    own = applied_rule(model, cfg.eval)
    assert (own.speedup_after, own.speedup_cost, own.max_alpha_step) == (1, 0.0, None)  # at once, no toll, no limit
    cfg.eval.speedup_after, cfg.eval.speedup_cost, cfg.eval.max_alpha_step = 3, 0.05, 0.2
    rule = make_policy("cart", LIBRARY, model, rule=selection_rule(cfg.eval)).rule
    assert (rule.speedup_after, rule.speedup_cost, rule.max_alpha_step) == (3, 0.05, 0.2)
    ckpt = tmp_path / "model.pt"
    shutil.copy(trained_checkpoint, ckpt)
    set_selection(ckpt, {"margin": 0.0, "hold": False, "speedup_after": 2, "speedup_cost": 0.03,
                         "max_alpha_step": 0.2})
    stored = load_model(ckpt)[0]
    assert (stored.speedup_after, stored.speedup_cost, stored.max_alpha_step) == (2, 0.03, 0.2)
    assert CartPolicy(stored).rule.max_alpha_step == 0.2
    set_selection(ckpt, {"margin": 0.0, "hold": False, "speedup_after": 0})
    with pytest.raises(CheckpointError, match=r"card.selection.speedup_after=0 must be a whole number >= 1"):
        load_model(ckpt)
    set_selection(ckpt, {"margin": 0.0, "hold": False, "max_alpha_step": 0})
    with pytest.raises(CheckpointError, match=r"card.selection.max_alpha_step=0 must be a number > 0 or null"):
        load_model(ckpt)
    set_selection(ckpt, {"margin": 0.0, "hold": False, "speedup_cost": -0.1})
    with pytest.raises(CheckpointError, match=r"card.selection.speedup_cost=-0.1 must be a number >= 0"):
        load_model(ckpt)


def test_a_rule_takes_the_models_own_value_wherever_it_leaves_a_key_unset():
    model = Scripted([])
    model.margin, model.hold, model.max_alpha_step = 0.05, True, 0.2
    rule = SelectionRule(margin=0.0, speedup_after=2).for_model(model)
    assert rule == SelectionRule(margin=0.0, hold=True, fall_gate=None, fall_cost=5.0, speedup_after=2,
                                 speedup_cost=0.0, max_alpha_step=0.2)
    assert rule.tracks_command and rule.restricts and not SelectionRule.of(Scripted([])).tracks_command
    # the trial key of an overridden rule: every set key in field order, the strings trial stores were keyed by
    full = SelectionRule(margin=0.02, hold=False, fall_gate=0.3, fall_cost=10, speedup_after=2, speedup_cost=0.02,
                         max_alpha_step=0.2)
    assert rule_key(full) == (":margin=0.02:no_hold:gate=0.3:fall_cost=10:speedup_after=2:speedup_cost=0.02"
                              ":max_alpha_step=0.2")
    assert rule_key(SelectionRule()) == "" and rule_key(SelectionRule(hold=True)) == ":hold"


def test_an_aggregation_round_drives_the_rule_through_each_episode_and_its_explored_commands():
    from cart.aggregation import rule_chooser

    nominal_alpha = float(SEQS[LIBRARY.nominal_index, 0, 0])
    faster = round(nominal_alpha + 0.2, 2)

    def alphas(choose, rng, n):
        return [round(float(SEQS[choose(None, rng, len(SEQS), {}), 0, 0]), 2) for _ in range(n)]

    # no exploration: the delay holds 0.6 through one faster choice; a new episode (stream) starts at the nominal
    choose = rule_chooser(Scripted([0.6, 0.8, 0.8, faster, faster]), 0.0, {"speedup_after": 2})
    assert alphas(choose, np.random.default_rng(0), 3) == [0.6, 0.6, 0.8]
    assert alphas(choose, np.random.default_rng(1), 2) == [nominal_alpha, faster]
    # hold with an unreachable margin keeps the command applied now: the nominal until an explored
    # random candidate, then that candidate's first command, whatever the model prefers
    rule = {"hold": True, "margin": 1e9}
    choose = rule_chooser(Scripted([0.6] * 40), 0.3, rule)
    seed, n = 3, 40
    executed = [choose(None, rng := np.random.default_rng(seed), len(SEQS), {})]
    executed += [choose(None, rng, len(SEQS), {}) for _ in range(n - 1)]
    stream = np.random.default_rng(seed)  # the chooser's draws: explore, then the random pick, each decision
    applied, explored = LIBRARY.nominal_index, 0
    for k in executed:
        explore_now, pick = stream.random() < 0.3, int(stream.integers(len(SEQS)))
        if explore_now:
            explored += 1
            assert k == pick
            applied = constant_candidate(SEQS, *SEQS[pick, 0].tolist())
        else:
            assert k == applied
    assert 0 < explored < n


def test_a_rounds_rule_is_its_set_keys_and_none_leaves_the_dataset_spec_as_before():
    from cart.aggregation import round_rule

    assert round_rule(compose("train")) == {}  # no "rule" key: earlier rounds' dataset hashes stand
    assert round_rule(compose("train", "aggregate.rule.speedup_after=3", "aggregate.rule.fall_cost=10")) == \
        {"fall_cost": 10.0, "speedup_after": 3}


def test_a_rounds_paradox_rate_replaces_the_terrains_in_its_dataset_spec_alone(tmp_path):
    from cart.aggregation import round_data_config
    from cart.data.generation import dataset_spec

    cfg = compose("train", "experiment=go2_drift_track3", "terrain.paradox_rate=0.1")
    plain, richer = (round_data_config(c, tmp_path) for c in (cfg, compose(
        "train", "experiment=go2_drift_track3", "terrain.paradox_rate=0.1", "aggregate.paradox_rate=0.4")))
    assert plain.terrain.paradox_rate == 0.1 and richer.terrain.paradox_rate == 0.4
    assert cfg.terrain.paradox_rate == 0.1  # the run's own terrain (its base dataset, its validation) is untouched
    library = build_library(OmegaConf.to_object(cfg.tss))
    spec_plain, spec_richer = dataset_spec(plain, library), dataset_spec(richer, library)
    assert spec_plain != spec_richer
    assert {k for k in spec_plain if spec_plain[k] != spec_richer[k]} == {"terrain"}
