"""Paired statistics and the course seed sets, on hand examples."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import compose

from cart.data.collect import episode_seeds
from cart.errors import ConfigError
from cart.eval.eval_config import split_offset, trial_seeds, validate_eval
from cart.eval.paired import clustered_bootstrap, mean_ratio, paired_bootstrap, paired_comparison, success_gain_pts


def _rows(method, successes, rate_vars, terrain="rough"):
    return [{"method": method, "terrain": terrain, "difficulty": 0.7, "trial": i, "success": s,
             "angular_rate_var": v} for i, (s, v) in enumerate(zip(successes, rate_vars, strict=True))]


def test_statistics_by_hand():
    a, b = np.array([1, 1, 0, 1.0]), np.array([0, 1, 0, 0.0])
    assert success_gain_pts(a, b) == pytest.approx(50.0)
    assert mean_ratio(np.array([1.0, 3.0]), np.array([2.0, 2.0])) == pytest.approx(1.0)
    assert mean_ratio(np.array([1.0, 1.0]), np.array([2.0, 2.0])) == pytest.approx(0.5)


def test_a_constant_paired_difference_has_a_degenerate_interval():
    # every course: a succeeds, b fails -> +100 points whatever the resample
    value, lo, hi = paired_bootstrap(np.ones(8), np.zeros(8), success_gain_pts, np.random.default_rng(0), 200)
    assert value == lo == hi == 100.0


def test_a_course_driven_by_two_replicates_is_one_draw_of_the_bootstrap():
    rng = np.random.default_rng(3)
    a, b = rng.uniform(1, 2, 12), rng.uniform(1, 2, 12)
    alone = paired_bootstrap(a, b, mean_ratio, np.random.default_rng(0), 300)
    # the same pairs twice over (two replicates that happened to drive alike): no new evidence
    twice = clustered_bootstrap(np.stack([a, a], 1), np.stack([b, b], 1), mean_ratio, np.random.default_rng(0), 300)
    assert twice == pytest.approx(alone)
    naive = paired_bootstrap(np.r_[a, a], np.r_[b, b], mean_ratio, np.random.default_rng(0), 300)
    assert naive[2] - naive[1] < 0.8 * (alone[2] - alone[1])  # as if 24 courses: too narrow
    # a replicate that did not drive a course (NaN) leaves that course's other pair in
    gap = np.stack([a, np.r_[np.nan, a[1:]]], 1)
    assert clustered_bootstrap(gap, np.stack([b, b], 1), mean_ratio, np.random.default_rng(0), 10)[0] == \
        pytest.approx((a.sum() + a[1:].sum()) / (b.sum() + b[1:].sum()))


def test_pairing_removes_course_difficulty():
    # b is a on every course plus 0.1 rad^2/s^2: a hard course is hard for both
    course = np.array([0.1, 2.0, 0.3, 5.0, 0.2, 3.0, 0.4, 1.0])
    rows = _rows("cart", [1] * 8, course) + _rows("nominal", [1] * 8, course + 0.1)
    cmp = paired_comparison(rows, "cart", "nominal", np.random.default_rng(0), 500)
    lo, hi = cmp["rate_var_ratio_ci95"]
    assert cmp["courses"] == 8 and hi < 1.0 and cmp["rate_var_significant"]
    assert cmp["success_gain_pts"] == 0.0 and not cmp["success_significant"]


def test_success_gain_interval_on_a_hand_example():
    # 10 courses: cart wins 4, loses 1, ties 5 -> +30 points; the CI stays within [-10, +70]
    cart = [1, 1, 1, 1, 0, 1, 1, 0, 0, 1]
    nominal = [0, 0, 0, 0, 1, 1, 1, 0, 0, 1]
    rows = _rows("cart", cart, [1.0] * 10) + _rows("nominal", nominal, [1.0] * 10)
    cmp = paired_comparison(rows, "cart", "nominal", np.random.default_rng(1), 2000)
    assert cmp["success_gain_pts"] == pytest.approx(30.0)
    lo, hi = cmp["success_gain_ci95"]
    assert -10.0 <= lo < 30.0 < hi <= 70.0
    only_common = paired_comparison(rows[:9] + rows[10:], "cart", "nominal", np.random.default_rng(1), 10)
    assert only_common["courses"] == 9  # a course one method did not drive is left out


def test_training_validation_and_test_course_seeds_are_disjoint():
    cfg = compose("evaluate", "eval.trials=200")
    test = {trial_seeds(cfg, i).terrain for i in range(200)}
    cfg.eval.split = "validation"
    validation = {trial_seeds(cfg, i).terrain for i in range(200)}
    assert split_offset(cfg) == 2_000_000
    data = compose("train").data
    from omegaconf import OmegaConf

    d = OmegaConf.to_object(data)
    training = {episode_seeds(d, shard, ep).terrain for shard in range(64) for ep in range(40)}
    assert not test & validation and not test & training and not validation & training
    cfg.eval.validation_seed_offset = 1_000_050
    with pytest.raises(ConfigError, match="never overlap"):
        validate_eval(cfg)
    cfg.eval.validation_seed_offset = 2_000_000
    cfg.eval.split = "train"
    with pytest.raises(ConfigError, match="eval.split"):
        validate_eval(cfg)


def test_headline_numbers_on_a_hand_example():
    from cart.eval.headline import headline_with_terrains

    def rows(method, success, rate_var, cost, time, terrain):
        axes = {f"{a}{k}_{s}": 0.0 for a in ("roll", "pitch", "yaw") for k in ("", "_rate") for s in ("mean", "var")}
        return [{"method": method, "terrain": terrain, "difficulty": 0.7, "trial": i, "success": s,
                 "angular_rate_var": rate_var, "cost": cost, "completion_time": time if s else float("nan"),
                 "distance_in_time": 5.0, "slip": 0.1, **axes} for i, s in enumerate(success)]

    data = []
    for terrain in ("rough", "boxes"):
        data += rows("nominal", [1, 0, 0, 1], 1.0, 0.4, 20.0, terrain)
        data += rows("cart", [1, 1, 0, 1], 0.6, 0.3, 21.0, terrain)
        data += rows("robust_oracle", [1, 1, 1, 1], 0.5, 0.2, 20.0, terrain)
        data += rows("oracle", [1, 1, 1, 1], 0.5, 0.0, 20.0, terrain)
    out = headline_with_terrains(data, n_boot=200)
    assert out["success"] == {"nominal": 0.5, "cart": 0.75, "robust_oracle": 1.0, "oracle": 1.0}
    assert out["success_gain_pts"] == pytest.approx(25.0)
    assert out["rate_var_improvement"] == pytest.approx(40.0)
    assert out["gap_closed"] == pytest.approx(0.5) and out["gap_closed_exact"] == pytest.approx(0.25)
    assert out["time_ratio"] == pytest.approx(21.0 / 20.0)
    assert set(out["per_terrain"]) == {"rough", "boxes"} and out["per_terrain"]["rough"]["success_gain_pts"] == 25.0
    assert out["targets_met"]["rate_var_improvement"] and out["targets_met"]["gap_closed"]
    assert out["targets_met"]["time_ratio"] and out["terrains_significantly_worse"] == []


def test_offline_train_validation_and_test_episodes_are_disjoint():
    from cart.data.datamodule import split_by_episode

    train, val, test = split_by_episode(np.arange(50), 0.2, seed=3, test_fraction=0.1)
    assert len(val) == 10 and len(test) == 5 and len(train) == 35
    assert not (train & val) and not (train & test) and not (val & test)
    assert train | val | test == set(range(50))
    _, val2, test2 = split_by_episode(np.arange(2), 0.5, test_fraction=0.1)
    assert test2 is val2  # too few episodes for a test split of its own


def test_training_only_options_keep_an_evaluations_fingerprint():
    from cart.eval.trial_store import fingerprint

    base = fingerprint(compose("evaluate"))
    assert fingerprint(compose("evaluate", "data.curriculum_epochs=10", "data.num_samples=99",
                               "model.loss.fall_weight=2.0")) == base
    for changed in ("data.warmup_decisions=2", "task.speed=0.5", "tss.seq_len=4", "controller.period=0.4"):
        assert fingerprint(compose("evaluate", changed)) != base, changed


def test_distance_gain_is_paired_and_reaches_the_verdict():
    from cart.eval.paired import verdict

    # neither method crosses; cart walks 1.5 m further on every course, however long the course
    course = np.array([2.0, 6.0, 3.5, 9.0, 4.0, 2.5])
    rows = [{**r, "distance": d} for r, d in zip(_rows("cart", [0] * 6, [1.0] * 6), course + 1.5, strict=True)]
    rows += [{**r, "distance": d} for r, d in zip(_rows("nominal", [0] * 6, [1.0] * 6), course, strict=True)]
    cmp = paired_comparison(rows, "cart", "nominal", np.random.default_rng(0), 300)
    assert cmp["distance_gain_m"] == pytest.approx(1.5) and cmp["distance_gain_ci95"] == pytest.approx([1.5, 1.5])
    assert cmp["distance_significant"] and not cmp["success_significant"]
    assert "distance walked +1.50 m" in verdict(cmp, "cart", "nominal")
    # rows without distances (older trial stores) give the other statistics only
    bare = paired_comparison(_rows("cart", [1, 0], [1.0, 1.0]) + _rows("nominal", [0, 0], [1.0, 1.0]), "cart",
                             "nominal", np.random.default_rng(0), 10)
    assert "distance_gain_m" not in bare and "distance walked" not in verdict(bare, "cart", "nominal")


def test_command_activity_by_hand():
    from cart.eval.statistics import command_activity

    rows = [{"alpha_profile": [1.0, 0.8, 0.8, 1.0, 1.0], "dh_profile": [0.0, 0.0, 0.0, 0.0, 0.04]},
            {"alpha_profile": [1.0, 1.0, 1.0], "dh_profile": [0.0, 0.0, 0.0]},
            {"alpha_profile": [1.0], "dh_profile": [0.0]}]  # one decision: no switch can be counted
    a = command_activity(rows)
    assert a["deviation_rate"] == pytest.approx((3 / 5 + 0.0) / 2)
    assert a["switch_rate"] == pytest.approx((3 / 4 + 0.0) / 2)  # 0.8 in, 0.8 -> 1.0, dh 0 -> 0.04
    assert np.isnan(command_activity([])["switch_rate"])
