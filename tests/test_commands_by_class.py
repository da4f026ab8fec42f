"""benchmarks/commands_by_class.py on stored trials: grouped by the rule that keyed them, a trial
driven twice counted once, trials without profiles left out, bad directories refused in one line."""

from __future__ import annotations

import json
import sys

import pytest
from conftest import load_benchmark

from cart.errors import ConfigError

WEIGHTS = "ab" * 32  # a weights digest's length


def _row(method: str, trial: int, alphas: list[float], surfaces: list[str]) -> dict:
    return {"terrain": "drift_grass", "difficulty": 0.3, "method": method, "trial": trial, "fell": False,
            "alpha_profile": alphas, "dh_profile": [0.0] * len(alphas), "surface_profile": surfaces}


def test_commands_by_class_groups_trials_by_rule(tmp_path, monkeypatch):
    bench = load_benchmark("commands_by_class")
    monkeypatch.setattr(sys.modules["evaluation_bench"], "RESULTS", tmp_path)
    cell = tmp_path / "grid" / "speedup_3"
    cell.mkdir(parents=True)
    slow, fast = f"{WEIGHTS}:margin=0:no_hold:fall_cost=10", f"{WEIGHTS}:margin=0:no_hold:fall_cost=5"
    entries = [(slow, _row("cart", 0, [0.4, 0.4, 0.6], ["drift/grass", "drift/grass", "grass/grass"])),
               (slow, _row("cart", 0, [0.4, 0.4, 0.6], ["drift/grass", "drift/grass", "grass/grass"])),  # again
               (fast, _row("cart", 0, [0.8, 0.6, 0.8], ["drift/grass", "drift/grass", "grass/grass"])),
               (None, _row("nominal", 0, [1.0, 1.0], ["drift/grass", "drift/drift"])),
               (slow, {"terrain": "drift_grass", "difficulty": 0.3, "method": "cart", "trial": 1, "visual": "drift"})]
    (cell / "trials.jsonl").write_text("".join(json.dumps({"model": m, "row": r}) + "\n" for m, r in entries))
    out = bench.main([f"dirs={tmp_path / 'grid'}", "result=by_class"])
    (record,) = out["directories"]
    assert record["dir"] == str(cell) and record["trials_without_profiles"] == 1
    by = {(g["rule"], g["method"]): g for g in record["groups"]}
    assert set(by) == {("margin=0:no_hold:fall_cost=10", "cart"), ("margin=0:no_hold:fall_cost=5", "cart"),
                       (None, "nominal")}
    slow_row = by[("margin=0:no_hold:fall_cost=10", "cart")]
    assert slow_row["trials"] == 1 and slow_row["classes"]["drift/grass"]["decisions"] == 2  # counted once
    assert slow_row["classes"]["drift/grass"]["mean_alpha"] == pytest.approx(0.4)
    assert by[("margin=0:no_hold:fall_cost=5", "cart")]["classes"]["drift/grass"]["mean_alpha"] == pytest.approx(0.7)
    assert by[(None, "nominal")]["classes"]["drift/drift"]["command"] == [1.0, 0.0]
    assert json.loads((tmp_path / "by_class.json").read_text())["command"].endswith("result=by_class")
    with pytest.raises(ConfigError, match="holds no trials.jsonl"):
        bench.main([f"dirs={tmp_path / 'missing'}"])
    (tmp_path / "context").mkdir()
    (tmp_path / "context" / "trials.jsonl").write_text(json.dumps({"model": slow, "row": entries[-1][1]}) + "\n")
    with pytest.raises(ConfigError, match="no stored trial has surface and command profiles"):
        bench.main([f"dirs={tmp_path / 'context'}"])
    with pytest.raises(ConfigError, match="unknown argument"):
        bench.main([f"dirs={cell}", "rule=x"])
