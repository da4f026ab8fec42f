"""The core maths against answers worked out by hand: losses, selection metrics, the cost
terms on a scripted trajectory, the bootstrap interval, the switch latency."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from cart.config.schema import CostConfig
from cart.data.cost import CostAccumulator, RobotScales
from cart.eval.statistics import bootstrap_ci
from cart.experiments.snow_grass import switch_latencies
from cart.modules import losses
from cart.modules.ranking import selection_metrics


# -- losses -------------------------------------------------------------------------------------
def test_standardise_by_hand():
    z = losses.standardise(torch.tensor([[1.0, 2.0, 3.0]]))  # mean 2, sample std 1
    assert z.tolist()[0] == pytest.approx([-1.0, 0.0, 1.0], abs=1e-5)


def test_robust_standardise_by_hand():
    # survivors 0.1, 0.2, 0.3: mean 0.2, std 0.1 -> z -1, 0, 1; the fall sits FALL_Z behind the worst
    z = losses.robust_standardise(torch.tensor([[0.1, 0.2, 0.3, 5.1]]), torch.tensor([[0, 0, 0, 1]]))
    assert z.tolist()[0] == pytest.approx([-1.0, 0.0, 1.0, 1.0 + losses.FALL_Z], abs=1e-4)


def test_listwise_by_hand():
    z = torch.tensor([[-1.0, 0.0, 1.0]])
    # uniform scores: cross-entropy against any target is log K
    assert float(losses.listwise(torch.zeros(1, 3), z)) == pytest.approx(math.log(3))
    # scores equal to the target's logits (-z / T): the loss is the target's entropy
    w = [math.exp(2.0), 1.0, math.exp(-2.0)]
    p = [x / sum(w) for x in w]
    entropy = -sum(q * math.log(q) for q in p)
    assert float(losses.listwise(-z / 0.5, z, temperature=0.5)) == pytest.approx(entropy, rel=1e-5)


def test_pairwise_by_hand():
    z = torch.tensor([[-1.0, 1.0]])  # candidate 0 clearly cheaper
    assert float(losses.pairwise(torch.tensor([[1.0, 0.0]]), z)) == pytest.approx(math.log(1 + math.exp(-1)))
    assert float(losses.pairwise(torch.tensor([[0.0, 1.0]]), z)) == pytest.approx(math.log(1 + math.e))
    # no pair further apart than the margin: zero, with a gradient path
    assert float(losses.pairwise(torch.tensor([[0.3, 0.1]]), torch.tensor([[0.0, 0.05]]))) == 0.0


def test_regression_fall_and_gain_losses_by_hand():
    assert float(losses.regression(torch.zeros(1, 3), torch.tensor([[-1.0, 0.0, 1.0]]))) == pytest.approx(2 / 3)
    assert float(losses.fall_loss(torch.zeros(2, 3), torch.ones(2, 3))) == pytest.approx(math.log(2))
    costs = torch.tensor([[0.30, 0.25, 0.40]])  # nominal is candidate 0: advantages 0, -0.05, +0.10
    exact = torch.tensor([[0.0, -0.05, 0.10]])
    assert float(losses.gain_loss(exact, costs, nominal=0)) == pytest.approx(0.0, abs=1e-7)
    # one advantage 0.05 J off at scale 0.1: Huber 0.5 * 0.5^2 on one of three entries
    off = exact + torch.tensor([[0.0, 0.05, 0.0]])
    assert float(losses.gain_loss(off, costs, nominal=0, scale=0.1)) == pytest.approx(0.125 / 3, rel=1e-4)


def test_unknown_loss_names_the_key():
    with pytest.raises(ValueError, match="model.loss.kind"):
        losses.rollout_loss("hinge", torch.zeros(1, 2), torch.zeros(1, 2))


# -- selection metrics --------------------------------------------------------------------------
def test_regret_and_spearman_by_hand():
    costs = torch.tensor([[0.5, 0.2, 0.4], [0.5, 0.2, 0.4]])
    scores = torch.tensor([[0.1, 0.9, 0.3],   # ranks the costs exactly: picks the best
                           [0.9, 0.1, 0.3]])  # ranks them in reverse: picks the worst
    m = selection_metrics(scores, costs, nominal=0)
    assert m["top1"].tolist() == [1.0, 0.0]
    assert m["regret"].tolist() == pytest.approx([0.0, 0.3])
    assert m["nominal_regret"].tolist() == pytest.approx([0.3, 0.3])
    assert m["random_regret"].tolist() == pytest.approx([1.1 / 3 - 0.2] * 2)
    assert m["spearman"].tolist() == pytest.approx([1.0, -1.0], abs=1e-6)


def test_a_forced_choice_and_fall_regret_by_hand():
    costs = torch.tensor([[0.5, 0.2, 5.4]])
    fell = torch.tensor([[False, False, True]])
    m = selection_metrics(torch.zeros(1, 3), costs, nominal=0, fell=fell, chosen=torch.tensor([2]))
    assert m["regret"].tolist() == pytest.approx([5.2])
    assert m["fall_regret"].tolist() == [1.0] and m["choice_falls"].tolist() == [1.0]
    assert m["nominal_falls"].tolist() == [0.0]


# -- the rollout cost on a scripted trajectory --------------------------------------------------
@pytest.fixture(scope="module")
def anymal_layout():
    from conftest import Sim

    return Sim("robot=anymal", "terrain=flat").layout


def test_cost_terms_on_a_scripted_trajectory(anymal_layout):
    lay = anymal_layout
    scales = RobotScales.of(lay)
    leg = 0.285 + 0.35  # ANYmal's thigh + shank (conf/robot/anymal.yaml, schema defaults)
    assert scales.v_char == pytest.approx(math.sqrt(9.81 * leg))
    assert scales.tau_char == pytest.approx(lay.mass * 9.81 / 4 * leg / 2)
    cfg = CostConfig(w_dq=1.0, w_track=1.0, w_effort=0.2, fall_penalty=5.0)
    acc = CostAccumulator(cfg, lay, k=2)
    nsens = int(max(lay.touch_adr.max(), np.max(lay.foot_vel_index)) + 1)
    sensors = np.zeros((2, nsens))
    sensors[0, lay.touch_adr] = 100.0  # rollout 0: four stance feet sliding forward at 0.1 m/s
    feet = np.asarray(lay.foot_vel_index).reshape(4, 6)
    sensors[0, feet[:, 0]] = 0.1
    sensors[1, feet[:, 0]] = 0.5  # rollout 1: feet in the air (no slip counted) ...
    force = np.zeros((2, int(np.max(lay.actuators)) + 1))
    force[1, lay.actuators] = 10.0  # ... 10 Nm on each of the 12 joints
    vel = np.array([[0.6, 0.0, 0.0], [0.0, 0.0, 0.0]])  # rollout 0 tracks 0.6 m/s, rollout 1 stands
    rot = np.stack([np.eye(3), np.eye(3)])
    target = np.array([[0.6, 0.0], [0.6, 0.0]])
    for tick in range(10):  # rollout 1 falls after 5 ticks: accumulation stops, the horizon stays 10
        acc.add(sensors, force, vel, rot, target, np.array([True, tick < 5]))
    j, terms = acc.result(10, fell=np.array([False, True]))
    v, tau = scales.v_char, scales.tau_char
    assert terms[0] == pytest.approx([4 * 0.1 / v, 0.0, 0.0])
    assert terms[1] == pytest.approx([0.0, 0.5 * 0.6 / v, 0.5 * 12 * 100.0 / (12 * tau ** 2)])
    assert j[0] == pytest.approx(0.4 / v)
    assert j[1] == pytest.approx(0.5 * 0.6 / v + 0.2 * 0.5 * 100.0 / tau ** 2 + 5.0)



def test_the_rate_term_by_hand(anymal_layout):
    lay = anymal_layout
    leg = 0.285 + 0.35
    scales = RobotScales.of(lay)
    assert scales.omega_char == pytest.approx(math.sqrt(9.81 / leg))
    nsens = int(max(lay.touch_adr.max(), np.max(lay.foot_vel_index)) + 1)
    sensors, force = np.zeros((2, nsens)), np.zeros((2, int(np.max(lay.actuators)) + 1))
    vel, rot = np.zeros((2, 3)), np.stack([np.eye(3), np.eye(3)])
    target = np.zeros((2, 2))
    omega = np.array([[0.3, 0.4, 0.0], [0.0, 0.0, 0.0]])  # rollout 0 rocks at 0.5 rad/s, rollout 1 is still
    acc = CostAccumulator(CostConfig(w_dq=1.0, w_track=1.0, w_effort=0.2, w_rate=2.0), lay, k=2)
    for _ in range(4):
        acc.add(sensors, force, vel, rot, target, np.array([True, True]), omega)
    j, terms = acc.result(4, fell=np.array([False, False]))
    assert terms.shape == (2, 4) and terms[0, 3] == pytest.approx(0.25 / (9.81 / leg)) and terms[1, 3] == 0.0
    assert j[0] == pytest.approx(2.0 * 0.25 / (9.81 / leg))
    with pytest.raises(ValueError, match="omega"):
        acc.add(sensors, force, vel, rot, target, np.array([True, True]))
    plain = CostAccumulator(CostConfig(), lay, k=2)  # w_rate 0: the paper's three terms, the rates unread
    plain.add(sensors, force, vel, rot, target, np.array([True, True]), omega)
    assert plain.result(1, fell=np.array([False, False]))[1].shape == (2, 3)


def test_the_rate_term_keeps_every_hash_unless_weighted():
    from conftest import compose
    from omegaconf import OmegaConf

    from cart.data.cost import cost_terms
    from cart.data.generation import dataset_spec, spec_hash
    from cart.eval.trial_store import fingerprint
    from cart.tss import build_library

    cfg = compose("train", "experiment=closed_loop")
    library = build_library(OmegaConf.to_object(cfg.tss))
    assert "w_rate" not in dataset_spec(cfg, library)["cost"]
    assert spec_hash(dataset_spec(cfg, library))[:12] == "5ad39b9cad06"  # the closed_loop dataset's hash before w_rate
    weighted = compose("train", "experiment=closed_loop", "cost.w_rate=1.0")
    assert spec_hash(dataset_spec(weighted, library)) != spec_hash(dataset_spec(cfg, library))
    assert cost_terms(weighted.cost) == ("dq", "track", "effort", "rate") and len(cost_terms(cfg.cost)) == 3
    base = fingerprint(compose("evaluate"))
    assert fingerprint(compose("evaluate", "cost.w_rate=0.0")) == base
    assert fingerprint(compose("evaluate", "cost.w_rate=1.0")) != base

# -- statistics and the switch latency ----------------------------------------------------------
def test_bootstrap_ci_by_hand():
    rng = np.random.default_rng(0)
    assert bootstrap_ci(np.full(5, 0.3), rng) == pytest.approx((0.3, 0.3))
    assert bootstrap_ci(np.array([np.nan, 2.0, 2.0]), rng) == pytest.approx((2.0, 2.0))  # NaN left out
    # two values 0 and 1: a resample's mean is 0, 0.5 or 1 with p 1/4, 1/2, 1/4 -> the 95 % interval is (0, 1)
    assert bootstrap_ci(np.array([0.0, 1.0]), rng, n=4000) == (0.0, 1.0)
    # 0/1 outcomes, 10 of 20: the interval brackets 0.5 with the normal approximation's width +-0.22
    lo, hi = bootstrap_ci(np.array([0.0, 1.0] * 10), rng, n=4000)
    assert lo == pytest.approx(0.5 - 1.96 * 0.5 / math.sqrt(20), abs=0.06)
    assert hi == pytest.approx(0.5 + 1.96 * 0.5 / math.sqrt(20), abs=0.06)
    assert all(math.isnan(x) for x in bootstrap_ci(np.array([]), rng))


def test_switch_latency_by_hand():
    tiles = ["snow", "paradox", "paradox", "paradox", "grass", "paradox", "paradox", "snow"]
    says = ["snow", "snow", "snow", "grass", "grass", "snow", "snow", "snow"]
    rows = [{"tile": t, "nearest": s, "physical": "grass" if t == "paradox" else t}
            for t, s in zip(tiles, says, strict=True)]
    out = switch_latencies(rows, "nearest", dt=0.4)
    assert out[0] == 2.0  # first visit: grass on its third decision
    assert math.isnan(out[1])  # second visit: never within the tile
    first = [{"tile": "paradox", "nearest": "grass", "physical": "grass"}]
    assert switch_latencies(first, "nearest", 0.4) == [0.0]
