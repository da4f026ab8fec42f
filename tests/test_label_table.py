# ruff: noqa: I001  (cart must be imported before mujoco)
"""Labels and a model's decisions per surface class (cart.eval.label_table, benchmarks/labels_by_class.py)."""

from __future__ import annotations

import cart  # noqa: F401

import json
import sys

import numpy as np
import pytest
import torch

from cart.errors import ConfigError
from cart.eval.label_table import decision_table, first_command_table, first_commands, label_table
from cart.modules.selection import expected_difference

from conftest import SMALL, load_benchmark

CONSTANTS = {(0.6, 0.0): 0, (0.8, 0.0): 2}  # library indices of the two held commands; index 1 is a ramp


def test_the_expected_best_weighs_a_fall_the_typical_best_counts_wins():
    # on powder 0.8 is cheaper on three samples of four and falls on the fourth (penalty 5)
    costs = np.array([[0.30, 9.0, 0.25], [0.30, 9.0, 0.25], [0.30, 9.0, 0.25], [0.30, 9.0, 5.25],
                      [0.25, 9.0, 0.20], [0.25, 9.0, 0.22]])
    fell = np.zeros_like(costs, dtype=bool)
    fell[3, 2] = True
    surfaces = ["grass/powder"] * 4 + ["grass/grass"] * 2
    table = label_table(costs, fell, surfaces, CONSTANTS)
    powder, grass = table["grass/powder"], table["grass/grass"]
    assert powder["samples"] == 4 and grass["samples"] == 2
    assert powder["typical_best"] == "0.80,+0.00" and powder["expected_best"] == "0.60,+0.00"
    assert powder["commands"]["0.80,+0.00"]["fell"] == 0.25 and powder["commands"]["0.60,+0.00"]["fell"] == 0.0
    assert powder["commands"]["0.80,+0.00"]["best_share"] == 0.75
    assert powder["commands"]["0.80,+0.00"]["mean_cost"] == pytest.approx(1.5)
    lo, hi = powder["commands"]["0.80,+0.00"]["ci95"]
    assert lo < 1.5 < hi and powder["commands"]["0.60,+0.00"]["ci95"] == pytest.approx([0.30, 0.30])
    assert grass["typical_best"] == grass["expected_best"] == "0.80,+0.00"
    assert "9.0" not in json.dumps(table)  # the ramp (index 1) is not a held command


def test_a_first_command_is_worth_its_cheapest_plan_per_sample():
    # candidates: hold 0.4, hold 0.8, 0.8 then 0.4 (a brake plan); holding 0.8 falls on sample 0
    sequences = np.array([[[0.4, 0.0]] * 4, [[0.8, 0.0]] * 4, [[0.8, 0.0]] + [[0.4, 0.0]] * 3])
    starts = first_commands(sequences)
    assert starts == {(0.4, 0.0): [0], (0.8, 0.0): [1, 2]}
    costs = np.array([[0.30, 5.20, 0.26], [0.30, 0.20, 0.27]])
    fell = np.array([[False, True, False], [False, False, False]])
    table = first_command_table(costs, fell, ["grass/grass"] * 2, starts)["grass/grass"]
    fast = table["commands"]["0.80,+0.00"]
    assert fast["mean_cost"] == pytest.approx((0.26 + 0.20) / 2) and fast["fell"] == 0.0
    assert table["expected_best"] == table["typical_best"] == "0.80,+0.00"
    held = label_table(costs, fell, ["grass/grass"] * 2, {(0.4, 0.0): 0, (0.8, 0.0): 1})["grass/grass"]
    assert held["expected_best"] == "0.40,+0.00"  # held for the whole horizon, 0.8 falls once


def test_decisions_are_shares_per_class_with_mean_fall_probabilities():
    firsts = [(0.8, 0.0), (0.8, 0.0), (0.6, 0.0), (0.6, 0.0)]
    probs = np.array([[0.1, 0.5, 0.3], [0.3, 0.5, 0.5], [0.0, 0.0, 0.0], [0.0, 0.0, 0.2]])
    table = decision_table(firsts, ["grass/powder", "grass/powder", "grass/grass", "grass/grass"], probs, CONSTANTS)
    assert table["grass/powder"]["chosen"] == {"0.80,+0.00": 1.0}
    assert table["grass/grass"]["chosen"] == {"0.60,+0.00": 1.0}
    assert table["grass/powder"]["fall_prob"] == pytest.approx({"0.60,+0.00": 0.2, "0.80,+0.00": 0.4})
    assert "fall_prob" not in decision_table(firsts, ["a/a"] * 4)["a/a"]  # a model without a fall head


def test_the_decision_splits_into_the_cost_heads_advantage_and_the_priced_fall_term():
    # two grass samples, candidates 0.6 (index 0), a ramp (1), 0.8 (2); the nominal is index 1 here
    firsts = [(0.6, 0.0), (0.6, 0.0)]
    probs = np.array([[0.01, 0.02, 0.03], [0.03, 0.02, 0.05]])
    advantage = np.array([[0.04, 0.0, 0.00], [0.02, 0.0, 0.02]])
    def rule(price):  # the rule's d_k at a price (cart.modules.selection), the nominal is index 1
        d = expected_difference(torch.tensor(advantage), torch.tensor(probs), 1, price)
        return decision_table(firsts, ["grass/grass"] * 2, probs, CONSTANTS, advantage, d.numpy())

    table = rule(20.0)
    row = table["grass/grass"]
    assert row["advantage"] == pytest.approx({"0.60,+0.00": 0.03, "0.80,+0.00": 0.01})
    # 20 J x (p_k - p_nominal): 0.6 at 20 x 0.0 = 0, 0.8 at 20 x 0.02 = 0.4
    assert row["fall_term"] == pytest.approx({"0.60,+0.00": 0.0, "0.80,+0.00": 0.4})
    assert row["expected_difference"] == pytest.approx({"0.60,+0.00": 0.03, "0.80,+0.00": 0.41})
    cheap = rule(0.5)
    d = cheap["grass/grass"]["expected_difference"]  # at 0.5 J the cost head decides: 0.8 is cheaper
    assert d["0.80,+0.00"] < d["0.60,+0.00"]
    unpriced = decision_table(firsts, ["grass/grass"] * 2, probs, CONSTANTS, advantage)["grass/grass"]
    assert "advantage" in unpriced and "fall_term" not in unpriced  # no rule's d_k: no decomposition


def test_the_benchmark_reads_a_dataset_and_scores_a_model_on_it(tmp_path, monkeypatch, trained_checkpoint):
    bench = load_benchmark("labels_by_class")
    monkeypatch.setattr(sys.modules["evaluation_bench"], "RESULTS", tmp_path)
    data = trained_checkpoint.parent.parent / "data"  # the dataset the fixture's model was trained on
    world = ["robot=anymal", "terrain=snow_grass", *SMALL[:3], "data.num_samples=12", "data.shard_size=6",
             "data.max_decisions=6", "data.workers=1", f"data.root={data}"]
    line = bench.main(["source=train", f"ckpt={trained_checkpoint}", "result=classes",
                       f"figure={tmp_path / 'classes.png'}", *world])
    result = json.loads((tmp_path / "classes.json").read_text())
    assert line["samples"] == result["samples"] == 12 and result["in_sample"]
    assert sum(v["samples"] for v in result["labels"].values()) == 12
    assert set(result["labels_by_first_command"]) == set(result["labels"])
    decided = result["models"][str(trained_checkpoint)]
    assert set(decided) == set(result["labels"])
    for row in decided.values():  # every sample's decision starts with one command
        assert sum(row["chosen"].values()) == pytest.approx(1.0)
        assert all(0.0 <= p <= 1.0 for p in row["fall_prob"].values())
        terms = zip(row["advantage"].values(), row["fall_term"].values(), row["expected_difference"].values(),
                    strict=True)
        assert all(a + f == pytest.approx(d) for a, f, d in terms)
    assert result["fall_cost"] == {str(trained_checkpoint): pytest.approx(5.0)}  # the model's own price
    assert "source=train" in result["command"] and result["software"]["torch"]
    assert (tmp_path / "classes.png").stat().st_size > 0 and result["figure"] == str(tmp_path / "classes.png")


def test_label_weights_reprices_a_dataset_from_its_stored_terms(tmp_path, monkeypatch, trained_checkpoint):
    """At the config's own weights the re-priced labels are the stored ones; a fall price moves each
    command's mean J by the price times its fall rate (one-decision labels: one plan per command)."""
    bench = load_benchmark("label_weights")
    monkeypatch.setattr(sys.modules["evaluation_bench"], "RESULTS", tmp_path)
    data = trained_checkpoint.parent.parent / "data"
    world = ["robot=anymal", "terrain=snow_grass", *SMALL[:3], "data.num_samples=12", "data.shard_size=6",
             "data.max_decisions=6", "data.workers=1", f"data.root={data}"]
    line = bench.main(["fall_penalty=0,5", "w_track=1,3", "result=weights", *world])
    result = json.loads((tmp_path / "weights.json").read_text())
    assert line["samples"] == result["samples"] == 12 and result["reproduces_stored_j"] < 1e-5
    tables = {(t["w_track"], t["fall_penalty"]): t["classes"] for t in result["tables"]}
    assert set(tables) == {(1.0, 0.0), (1.0, 5.0), (3.0, 0.0), (3.0, 5.0)}
    for surface, priced in tables[(1.0, 5.0)].items():
        free = tables[(1.0, 0.0)][surface]
        for command, cost in priced["mean_cost"].items():
            assert cost - free["mean_cost"][command] == pytest.approx(5.0 * priced["fell"][command], abs=1e-5)
        assert all(tables[(3.0, 0.0)][surface]["mean_cost"][c] >= free["mean_cost"][c] for c in free["mean_cost"])
    with pytest.raises(ConfigError, match="w_track=fast"):
        bench.main(["w_track=fast", *world])


def test_the_benchmark_names_a_bad_argument(tmp_path):
    bench = load_benchmark("labels_by_class")
    with pytest.raises(ConfigError, match="source=labels: one of probe, train"):
        bench.main(["source=labels"])
    with pytest.raises(ConfigError, match="samples='many'"):
        bench.main(["samples=many"])
    with pytest.raises(ConfigError, match="margin=-1"):
        bench.main(["margin=-1"])
    with pytest.raises(ConfigError, match="no model file there"):
        bench.main([f"ckpt={tmp_path / 'none.pt'}"])
