"""Choosing CART's rule by its falls above the constant-command line on validation courses
(cart.eval.constant_line, benchmarks/selection_rule.py criterion=line)."""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import pytest
from conftest import SMALL, compose, load_benchmark

from cart.errors import ConfigError
from cart.eval.constant_line import constant_rows, courses_of, line_score, points
from cart.eval.margin import best_row, validation_courses
from cart.eval.runner import run_trials
from cart.modules.model_io import load_model

COURSES = [("grass_powder", 0.3, i, 2_000_000 + i) for i in range(4)]


def rows(method: str, times: list[float], fell: list[bool]) -> list[dict]:
    return [{"method": method, "terrain": t, "difficulty": d, "trial": i, "terrain_seed": s, "time": time,
             "fell": f} for (t, d, i, s), time, f in zip(COURSES, times, fell, strict=True)]


def store(directory: Path, trials: list[dict]) -> Path:
    directory.mkdir(parents=True)
    (directory / "trials.jsonl").write_text("".join(json.dumps({"model": None, "row": r}) + "\n" for r in trials))
    return directory


def test_falls_above_the_line_worked_by_hand(tmp_path):
    fast = store(tmp_path / "fast", rows("nominal", [10] * 4, [True, True, False, False]))  # 2 falls at 10 s
    slow = store(tmp_path / "slow", rows("conservative", [20] * 4, [False] * 4))  # none at 20 s
    line = constant_rows([fast, slow], COURSES)
    assert points(line) == [[10.0, 2], [20.0, 0]]
    # at 15 s the line holds 1 fall of 4: a rule with none there is one fall below it
    below = line_score(rows("cart", [15] * 4, [False] * 4), line, COURSES)
    assert below["falls_above_line"] == pytest.approx(-1.0) and below["falls"] == 0 and below["time"] == 15
    assert below["beyond_line"] is None and below["line"] == [[10.0, 2.0], [20.0, 0.0]]
    # as fast as the fast command with its falls: on the line; slower than the slowest: held to its falls
    assert line_score(rows("cart", [10] * 4, [True, False, True, False]), line, COURSES)["falls_above_line"] == 0
    crawl = line_score(rows("cart", [30] * 4, [True] + [False] * 3), line, COURSES)
    assert crawl["falls_above_line"] == pytest.approx(1.0) and crawl["beyond_line"] == "slower"
    lo, hi = below["falls_above_line_ci95"]
    assert lo <= -1.0 <= hi


def test_the_line_criterion_chooses_the_fewest_falls_above_it_ties_by_success():
    table = [{"margin": 0.0, "success_rate": 0.9, "cost": 1.0, "falls_above_line": 2.0},
             {"margin": 0.1, "success_rate": 0.2, "cost": 1.0, "falls_above_line": -1.0},
             {"margin": 0.2, "success_rate": 0.5, "cost": 1.0, "falls_above_line": -1.0}]
    assert best_row(table)["margin"] == 0.0  # courses crossed in time
    assert best_row(table, "line")["margin"] == 0.2
    with pytest.raises(ConfigError, match="criterion=fast: one of success, line"):
        best_row(table, "fast")


def test_a_line_of_other_courses_or_methods_is_refused_in_one_line(tmp_path):
    slow = store(tmp_path / "slow", rows("conservative", [20] * 4, [False] * 4))
    with pytest.raises(ConfigError, match="the line needs two constant-command evaluations"):
        constant_rows([slow], COURSES)
    model = store(tmp_path / "model", rows("cart", [10] * 4, [False] * 4))
    with pytest.raises(ConfigError, match=f"line: {model} holds no trials of one constant command"):
        constant_rows([slow, model], COURSES)
    other = store(tmp_path / "other", [{**r, "terrain_seed": r["terrain_seed"] + 1}  # the test split's, say
                                       for r in rows("nominal", [10] * 4, [False] * 4)])
    with pytest.raises(ConfigError, match=f"line: {other} did not drive 4 of the 4 courses"):
        constant_rows([slow, other], COURSES)
    with pytest.raises(ConfigError, match=f"line: {tmp_path / 'none'} holds no trials"):
        constant_rows([slow, tmp_path / "none"], COURSES)


def test_validation_courses_are_the_validation_split_seeds():
    cfg = compose("evaluate", "experiment=go2_powder")
    courses = validation_courses(cfg, 3)
    assert [c[2] for c in courses] == [0, 1, 2] and {c[0] for c in courses} == {"grass_powder"}
    assert [c[3] for c in courses] == [int(cfg.eval.validation_seed_offset) + i for i in range(3)]
    assert courses_of(cfg, 3) != courses  # the test split's courses are others


def test_selection_rule_chooses_on_the_line_of_constants_driven_on_its_validation_courses(
        tmp_path, monkeypatch, trained_checkpoint):
    bench = load_benchmark("selection_rule")
    monkeypatch.setattr(sys.modules["evaluation_bench"], "RESULTS", tmp_path)
    world = ["robot=anymal", "terrain=snow_grass", *SMALL[:3], "eval.workers=1", "eval.max_decisions=3",
             "eval.terrains=[snow_grass]", "eval.difficulties=[0.3]"]
    dirs = []
    for alpha in (0.6, 1.0):  # what `cart.evaluate eval.split=validation eval.methods=[conservative]` drives
        cfg = compose("evaluate", *world, "eval.split=validation", "eval.trials=2", "eval.methods=[conservative]",
                      f"eval.conservative_alpha={alpha}")
        run_trials(cfg, tmp_path / f"const_{alpha}", progress=False)
        dirs.append(str(tmp_path / f"const_{alpha}"))
    ckpt = tmp_path / "model.pt"
    shutil.copy(trained_checkpoint, ckpt)
    with pytest.raises(ConfigError, match="did not drive 1 of the 3 courses"):  # refused before any trial
        bench.main([f"ckpt={ckpt}", "margins=0", "trials=3", "criterion=line", f"line={','.join(dirs)}",
                    f"out={tmp_path / 'trials'}", *world])
    assert not (tmp_path / "trials").exists()
    line = bench.main([f"ckpt={ckpt}", "result=line", "margins=0,0.5", "trials=2", "criterion=line",
                       f"line={','.join(dirs)}", f"out={tmp_path / 'trials'}", "store=true", *world])
    result = json.loads((tmp_path / "line.json").read_text())
    table = result["table"]
    assert result["criterion"] == "line" and result["line"] == dirs and len(table) == 3
    assert [len(p) for p in result["line_points"]] == [2, 2] and all(0 <= p[1] <= 2 for p in result["line_points"])
    assert all(isinstance(r["falls_above_line"], float) and 0 <= r["falls"] <= 2 for r in table)
    best = min(table, key=lambda r: (r["falls_above_line"], -r["success_rate"], r["cost"]))
    assert (line["chosen"]["margin"], line["chosen"]["hold"]) == (best["margin"], best["hold"])
    assert load_model(ckpt)[1].selection["criterion"] == "line"
