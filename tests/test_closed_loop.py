"""Closed-loop trials (groundwork of the evaluation issue): every method drives an episode."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import torch
from conftest import ROOT, compose
from omegaconf import OmegaConf

from cart.data.collect import episode_seeds
from cart.errors import ConfigError
from cart.eval.closed_loop import run_trial
from cart.eval.policies import FixedCommand, look_commands, make_policy
from cart.eval.statistics import closed_loop_targets
from cart.modules.build import build_model
from cart.modules.model_io import RECORDED, save_model
from cart.tss import build_library

TINY = ["terrain=rough", "tss.alphas=[0.6,0.8,1.0,1.2]", "tss.dhs=[-0.04,0.0,0.04]", "tss.seq_len=1",
        "task.image_height=24", "task.image_width=32"]


def _setup(*overrides: str):
    cfg = compose("train", *TINY, *overrides)
    return cfg, build_library(OmegaConf.to_object(cfg.tss)), OmegaConf.to_object(cfg.data)


@pytest.mark.parametrize("method", ["nominal", "conservative", "random", "oracle", "cart"])
def test_each_method_runs_an_episode(method):
    cfg, library, data = _setup()
    model = build_model(cfg, library) if method == "cart" else None
    out = run_trial(cfg, library, make_policy(method, library, model), episode_seeds(data, 99, 0), max_decisions=3,
                    blind_schedule=[False, True, False])
    assert out["method"] == method and out["decisions"] == 3
    assert np.isfinite(out["cost"]) and out["time"] > 1.0 and out["distance"] > 0.0
    assert len(out["alpha_profile"]) == 3
    assert out["surface_profile"] == ["concrete/concrete"] * 3  # the ground under the base: the start tile
    # the base's mean forward speed per decision: walking forward, below a run, about the distance's pace
    assert len(out["speed_profile"]) == 3 and all(0.0 < v < 3.0 for v in out["speed_profile"])
    if method == "conservative":
        assert set(out["alpha_profile"]) == {0.6}


def test_a_command_drives_the_same_trial_whatever_precision_the_policy_holds_it_in():
    """A model or library holds 0.6 as float32 (0.6000000238); the controller must get the 0.6 a
    fixed command gives, or two methods commanding alike drift apart (a fall, 80 s on)."""
    cfg, library, data = _setup()
    rows = [run_trial(cfg, library, FixedCommand("conservative", a, d), episode_seeds(data, 99, 0), 3)
            for a, d in ((0.6, 0.04), (np.float32(0.6), np.float32(0.04)))]
    assert rows[0]["alpha_profile"] == rows[1]["alpha_profile"] == [0.6] * 3
    assert rows[1]["dh_profile"] == [0.04] * 3
    assert rows[0]["distance"] == rows[1]["distance"] and rows[0]["cost"] == rows[1]["cost"]


def test_oracle_cost_is_no_higher_than_any_other_method_on_the_same_seeds():
    cfg, library, data = _setup()
    seeds = [episode_seeds(data, 99, i) for i in range(3)]
    means = {}
    for method in ("oracle", "nominal", "conservative", "random"):
        policy = make_policy(method, library)
        means[method] = np.mean([run_trial(cfg, library, policy, episode_seeds(data, 99, i), 5)["cost"]
                                 for i in range(len(seeds))])
    assert all(means["oracle"] <= v + 1e-9 for v in means.values()), means


def test_unknown_method_and_missing_model_are_clear_errors():
    cfg, library, _ = _setup()
    with pytest.raises(ConfigError, match="eval.methods"):
        make_policy("teleport", library)
    with pytest.raises(ConfigError, match="ckpt"):
        make_policy("cart", library)
    with pytest.raises(ConfigError, match="eval.look_commands"):
        make_policy("look_only", library)
    with pytest.raises(ConfigError, match=r"eval.look_commands.grass: \[0.8\] is not \[alpha, dh\]"):
        look_commands(OmegaConf.create({"look_commands": {"grass": [0.8]}}))
    with pytest.raises(ConfigError, match="eval.look_commands: required by look_only"):
        look_commands(OmegaConf.create({"look_commands": None}), ["nominal", "look_only"])
    assert look_commands(OmegaConf.create({"look_commands": {"ice": [0.6, 0]}})) == {"ice": (0.6, 0.0)}


def _evaluate(tmp_path, *overrides: str):
    return subprocess.run([sys.executable, "-m", "cart.evaluate", *TINY, "eval.trials=2", "eval.max_decisions=4",
                           "eval.workers=2", f"hydra.run.dir={tmp_path / 'eval'}", *overrides], cwd=ROOT,
                          capture_output=True, text=True, timeout=600)


def test_evaluate_cli_writes_report_and_json_line(tmp_path):
    cfg, library, _ = _setup()
    ckpt = tmp_path / "model.pt"
    # The parts of a training config that a checkpoint needs (the rest refers to Hydra's run).
    save_model(ckpt, build_model(cfg, library), OmegaConf.masked_copy(cfg, RECORDED), {})
    result = _evaluate(tmp_path, f"ckpt={ckpt}", "eval.methods=[nominal,oracle,cart]")
    assert result.returncode == 0, result.stderr[-3000:]
    out = json.loads(result.stdout.strip().splitlines()[-1])
    assert set(out["methods"]) == {"nominal", "oracle", "cart"}
    assert set(out["avg_improvement"]) == {"nominal", "mean"}
    assert set(out["targets"]) == {"success_gain_pts", "rate_var_improvement", "time_ratio", "gap_closed"}
    for name in ("results.csv", "summary.md", "angular_rate_variance.png", "command_profile.png",
                 "success_vs_difficulty.png"):
        assert (tmp_path / "eval" / name).stat().st_size > 0
    assert (tmp_path / "eval" / "results.csv").read_text().count("\n") == 1 + 2 * 3
    assert json.loads((tmp_path / "eval" / "result.json").read_text()) == out
    assert torch.load(ckpt, weights_only=True)["config"]["tss"]["seq_len"] == 1


def test_scenarios_resume_and_refuse_a_foreign_directory(tmp_path):
    grid = ["eval.methods=[nominal,conservative]", "eval.trials=1", "eval.max_decisions=2",
            "eval.terrains=[rough,boxes]", "eval.difficulties=[0.2,0.6]"]
    first = _evaluate(tmp_path, *grid)
    assert first.returncode == 0, first.stderr[-3000:]
    out = tmp_path / "eval"
    csv_first = (out / "results.csv").read_text()
    assert csv_first.count("\n") == 1 + 2 * 2 * 2
    summary = (out / "summary.md").read_text()
    assert "boxes d=0.6" in summary and "All scenarios pooled" in summary
    # a kill mid-write: keep 3 finished trials and half a line; the rerun completes the rest
    lines = (out / "trials.jsonl").read_text().splitlines()
    (out / "trials.jsonl").write_text("\n".join(lines[:3]) + "\n" + lines[3][:40])
    again = _evaluate(tmp_path, *grid)
    assert again.returncode == 0, again.stderr[-3000:]
    assert (out / "results.csv").read_text() == csv_first
    # the cut line was dropped, not joined to the next row: every line is one whole trial
    rows = [json.loads(line)["row"] for line in (out / "trials.jsonl").read_text().splitlines()]
    assert len(rows) == 8 and len({(r["terrain"], r["difficulty"], r["method"], r["trial"]) for r in rows}) == 8
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    foreign = _evaluate(tmp_path, *grid, "eval.conservative_alpha=0.8")
    assert foreign.returncode == 2 and "hydra.run.dir" in foreign.stderr and "Traceback" not in foreign.stderr
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before  # .hydra/ included
    assert (out / ".hydra" / "config.yaml").exists()
    assert json.loads((out / ".hydra" / "software.json").read_text())["mujoco"]  # what it was measured with


def test_look_only_commands_its_table_for_the_look_under_the_base(tmp_path):
    result = _evaluate(tmp_path, "eval.methods=[look_only]", "eval.trials=1", "eval.max_decisions=3",
                       "eval.look_commands={concrete:[0.6,0.04],grass:[1.2,0.0]}")
    assert result.returncode == 0, result.stderr[-3000:]
    row = json.loads((tmp_path / "eval" / "trials.jsonl").read_text().splitlines()[0])["row"]
    assert row["surface_profile"] == ["concrete/concrete"] * 3  # the start tile
    assert row["alpha_profile"] == [0.6] * 3 and row["dh_profile"] == pytest.approx([0.04] * 3)


def test_a_new_checkpoint_reuses_the_baselines_trials(tmp_path):
    cfg, library, _ = _setup()
    subset = OmegaConf.masked_copy(cfg, RECORDED)
    first, second = tmp_path / "a.pt", tmp_path / "b.pt"
    save_model(first, build_model(cfg, library), subset, {})
    model = build_model(cfg, library)
    torch.nn.init.constant_(next(model.scorer.parameters()), 0.5)  # other bytes, other choices
    save_model(second, model, subset, {})
    grid = ["eval.methods=[nominal,cart]", "eval.trials=1", "eval.max_decisions=2"]
    assert _evaluate(tmp_path, *grid, f"ckpt={first}").returncode == 0
    result = _evaluate(tmp_path, *grid, f"ckpt={second}")
    assert result.returncode == 0, result.stderr[-3000:]
    lines = [json.loads(line) for line in (tmp_path / "eval" / "trials.jsonl").read_text().splitlines()]
    assert sorted(e["row"]["method"] for e in lines) == ["cart", "cart", "nominal"]  # nominal ran once
    carts = [e["model"] for e in lines if e["row"]["method"] == "cart"]
    assert len(set(carts)) == 2 and lines[-1]["row"]["method"] == "cart"
    assert [e["model"] for e in lines if e["row"]["method"] == "nominal"] == [None]
    assert (tmp_path / "eval" / "results.csv").read_text().count("\n") == 3


def test_blind_takes_its_own_checkpoint(tmp_path):
    cfg, library, _ = _setup("ablation=blind")
    ckpt = tmp_path / "blind.pt"
    save_model(ckpt, build_model(cfg, library), OmegaConf.masked_copy(cfg, RECORDED), {})
    out = json.loads(_evaluate(tmp_path, "eval.methods=[nominal,blind]", "eval.trials=1", "eval.max_decisions=2",
                               f"eval.checkpoints.blind={ckpt}").stdout.strip().splitlines()[-1])
    assert set(out["methods"]) == {"nominal", "blind"}


def test_closed_loop_targets_on_a_hand_example():
    def row(method, terrain, success, rate_var, cost, time=10.0):
        return {"method": method, "terrain": terrain, "difficulty": 0.8, "success": success, "fell": not success,
                "completion_time": time if success else float("nan"), "distance_in_time": 1.0, "cost": cost,
                "slip": 0.1, "angular_rate_var": rate_var,
                **{f"{a}{k}_{s}": 0.0 for a in ("roll", "pitch", "yaw") for k in ("", "_rate")
                   for s in ("mean", "var")}}
    rows = [row("nominal", "rough", True, 1.0, 0.5), row("nominal", "rough", False, 1.0, 0.5),
            row("cart", "rough", True, 0.5, 0.3, 11.0), row("cart", "rough", True, 0.5, 0.3, 11.0),
            row("oracle", "rough", True, 0.4, 0.1), row("oracle", "rough", True, 0.4, 0.1),
            row("nominal", "boxes", False, 2.0, 1.0), row("cart", "boxes", False, 2.0, 1.0),
            row("oracle", "boxes", True, 1.0, 0.6)]
    t = closed_loop_targets(rows)
    assert t["success_gain_pts"] == pytest.approx((50.0 + 0.0) / 2)  # rough +50 points, boxes 0, averaged
    assert t["rate_var_improvement"] == pytest.approx((50.0 + 0.0) / 2)
    assert t["time_ratio"] == pytest.approx(11.0 / 10.0)
    nominal, cart, oracle = (0.5 + 0.5 + 1.0) / 3, (0.3 + 0.3 + 1.0) / 3, (0.1 + 0.1 + 0.6) / 3
    assert t["gap_closed"] == pytest.approx((nominal - cart) / (nominal - oracle))


@pytest.mark.parametrize(("overrides", "needle"), [
    (["eval.methods=[teleport]"], "eval.methods"),
    (["eval.methods=[nominal]", "eval.terrains=[lava]"], "eval.terrains"),
    (["eval.methods=[nominal]", "eval.difficulties=[1.5]"], "eval.difficulties"),
    (["eval.trials=0"], "eval.trials"),
    (["eval.methods=[cart]"], "ckpt"),
    (["eval.methods=[cart]", "ckpt=/nonexistent/model.pt"], "ckpt"),
    (["eval.methods=[look_only]"], "eval.look_commands: required by look_only"),
    (["eval.methods=[look_only]", "eval.look_commands={grass:0.8}"], "eval.look_commands.grass: 0.8 is not"),
])
def test_evaluate_bad_input_is_one_clear_error(tmp_path, overrides, needle):
    result = _evaluate(tmp_path, *overrides)
    assert result.returncode != 0 and needle in result.stderr and "Traceback" not in result.stderr


def test_corrupt_checkpoint_is_a_clear_error(tmp_path):
    bad = tmp_path / "model.pt"
    bad.write_bytes(b"not a checkpoint")
    result = _evaluate(tmp_path, "eval.methods=[cart]", f"ckpt={bad}")
    assert result.returncode != 0 and "ckpt" in result.stderr and "Traceback" not in result.stderr
