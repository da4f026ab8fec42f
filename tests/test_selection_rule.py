"""benchmarks/selection_rule.py: the margin and the hold rule chosen on validation courses."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

import pytest
from conftest import ROOT, SMALL, compose, load_benchmark

from cart.errors import ConfigError
from cart.modules.model_io import load_model


def test_evaluation_takes_an_experiment_and_its_eval_settings():
    cfg = compose("evaluate", "experiment=go2_powder")
    assert list(cfg.eval.terrains) == ["grass_powder"] and cfg.eval.hold is True
    assert cfg.controller.policy_path.endswith("policy.onnx") and cfg.task.speed == 0.5


@pytest.mark.parametrize(("argument", "message"), [
    ("margins=0,x", "error: margins=0,x: a comma-separated list of numbers"),
    ("margins=0,-0.1", "error: margins=0,-0.1: every margin must be >= 0"),
    ("trials=0", "error: trials=0: a whole number of validation courses >= 1"),
    ("result=../x", "error: result='../x': a file stem"),
    ("store=yes", "error: store=yes: true or false"),
    ("speedups=1,0", "error: speedups=1,0: whole numbers of decisions >= 1"),
    ("speedups=1.5", "error: speedups=1.5: whole numbers of decisions >= 1"),
    ("speedup_costs=0,-1", "error: speedup_costs=0,-1: every speed-up cost must be >= 0"),
    ("alpha_steps=none,0", "error: alpha_steps=none,0: none or numbers > 0"),
    ("fall_costs=none,-1", "error: fall_costs=none,-1: none or numbers >= 0"),
    ("fall_costs=cheap", "error: fall_costs=cheap: a comma-separated list of numbers"),
    ("criterion=fast", "error: criterion=fast: one of success, line"),
    ("criterion=line", "error: criterion=line: give line=DIR,DIR"),
])
def test_selection_rule_refuses_bad_input_in_one_line(tmp_path, argument, message):
    run = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "selection_rule.py"),
                          f"ckpt={tmp_path / 'model.pt'}", argument], capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 2 and run.stderr.strip().splitlines()[-1].startswith(message)
    assert not list(tmp_path.iterdir())  # nothing written


def test_selection_rule_without_a_model_file_names_the_key(tmp_path):
    run = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "selection_rule.py"),
                          f"ckpt={tmp_path / 'none.pt'}"], capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 2 and run.stderr.strip().endswith("no model file there (a train.py run's model.pt)")


def test_selection_rule_drives_each_rule_on_validation_courses_and_picks_one(tmp_path, monkeypatch,
                                                                             trained_checkpoint):
    bench = load_benchmark("selection_rule")
    monkeypatch.setattr(sys.modules["evaluation_bench"], "RESULTS", tmp_path)
    out = tmp_path / "trials"
    world = ["robot=anymal", "terrain=snow_grass", *SMALL[:3], "eval.workers=1", "eval.max_decisions=3",
             "eval.terrains=[snow_grass]", "eval.difficulties=[0.3]"]
    ckpt = tmp_path / "model.pt"  # a copy: the choice is stored in its card
    shutil.copy(trained_checkpoint, ckpt)
    line = bench.main([f"ckpt={ckpt}", "result=rule", "margins=0,0.5", "speedups=1,2", "speedup_costs=0,0.5",
                       "trials=1", f"out={out}", "store=true", *world])
    result = __import__("json").loads((tmp_path / "rule.json").read_text())
    # per speed-up cost and delay: margin 0 once (the hold rule changes nothing there), the other with and
    # without hold
    rules = [(r["speedup_cost"], r["speedup_after"], r["hold"], r["margin"]) for r in result["table"]]
    assert rules == [(c, d, h, m) for c in (0.0, 0.5) for d in (1, 2)
                     for h, m in [(False, 0.0), (False, 0.5), (True, 0.5)]]
    assert all(r["trials"] == 1 and 0.0 <= r["success_rate"] <= 1.0 for r in result["table"])
    # how each rule follows the feel is reported beside it (None where no paradox visit can tell)
    assert all(r["switch_fraction"] is None or 0.0 <= r["switch_fraction"] <= 1.0 for r in result["table"])
    assert all(isinstance(r["switch_visits"], int) and r["switch_visits"] >= 0 for r in result["table"])
    chosen = result["chosen"]
    assert (chosen["speedup_cost"], chosen["speedup_after"], chosen["hold"], chosen["margin"]) in rules
    chosen = line["chosen"]
    assert chosen["fall_cost"] == load_model(trained_checkpoint)[0].fall_cost  # the price the table ran under
    assert line["override"] == (f"eval.hold={str(chosen['hold']).lower()} eval.margin={chosen['margin']:g} "
                                f"eval.fall_cost={chosen['fall_cost']:g} eval.speedup_after={chosen['speedup_after']} "
                                f"eval.speedup_cost={chosen['speedup_cost']:g} eval.max_alpha_step=null")
    assert len(result["model_sha256"]) == 64 and "trials=1" in result["command"] and result["stored"]
    # stored: the model now runs the chosen margin and hold rule wherever eval.margin and eval.hold are unset
    model, card = load_model(ckpt)
    assert (model.margin, model.hold, model.fall_cost, model.speedup_after, model.speedup_cost) == (
        chosen["margin"], chosen["hold"], chosen["fall_cost"], chosen["speedup_after"], chosen["speedup_cost"])
    assert card.selection["by"] == "benchmarks/selection_rule.py" and len(card.selection["table"]) == 12
    # validation courses only, each rule's trials in its own resumable directory
    for sub in ("no_hold/margin_0", "no_hold/margin_0.5", "hold/margin_0.5", "speedup_2/no_hold/margin_0",
                "speedup_2/hold/margin_0.5", "speedup_cost_0.5/no_hold/margin_0",
                "speedup_cost_0.5/speedup_2/hold/margin_0.5"):
        rows = (out / sub / "trials.jsonl").read_text().splitlines()
        assert len(rows) == 1 and '"method": "cart"' in rows[0]


def test_selection_rule_tables_the_fall_price_and_stores_the_chosen_one(tmp_path, monkeypatch, trained_checkpoint):
    bench = load_benchmark("selection_rule")
    monkeypatch.setattr(sys.modules["evaluation_bench"], "RESULTS", tmp_path)
    out = tmp_path / "trials"
    world = ["robot=anymal", "terrain=snow_grass", *SMALL[:3], "eval.workers=1", "eval.max_decisions=3",
             "eval.terrains=[snow_grass]", "eval.difficulties=[0.3]"]
    ckpt = tmp_path / "model.pt"
    shutil.copy(trained_checkpoint, ckpt)
    own = load_model(ckpt)[0].fall_cost
    with pytest.raises(ConfigError, match="eval.fall_cost: give fall_costs="):  # one price or a table, not both
        bench.main([f"ckpt={ckpt}", "fall_costs=1,2", "eval.fall_cost=3", *world])
    line = bench.main([f"ckpt={ckpt}", "result=price", "margins=0", "fall_costs=none,1000", "trials=1",
                       f"out={out}", "store=true", *world])
    result = json.loads((tmp_path / "price.json").read_text())
    assert [(r["fall_cost"], r["margin"]) for r in result["table"]] == [(own, 0.0), (1000.0, 0.0)]
    assert line["chosen"]["fall_cost"] in (own, 1000.0) and f"eval.fall_cost={line['chosen']['fall_cost']:g}" in \
        line["override"]
    assert load_model(ckpt)[0].fall_cost == line["chosen"]["fall_cost"]  # stored with the margin
    # the model's own price keeps the layout of a table without prices; another gets its own directory
    # (a trial records the whole rule it ran, the price included)
    for sub, priced in (("no_hold/margin_0", False), ("fall_cost_1000/no_hold/margin_0", True)):
        rows = (out / sub / "trials.jsonl").read_text().splitlines()
        assert len(rows) == 1 and ("fall_cost=1000" in json.loads(rows[0])["model"]) == priced
