"""The paper's studies at a tiny scale: each runs end to end and writes numbers; bad input is one line."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT, compose
from omegaconf import OmegaConf

from cart.errors import ConfigError
from cart.experiments.sweep_summary import collect
from cart.modules.build import build_model
from cart.modules.model_io import RECORDED, save_model
from cart.tss import build_library

SMALL = ["task.image_height=24", "task.image_width=32", "tss.seq_len=1", "study.workers=1", "eval.workers=1"]


def study(name: str, tmp_path, *overrides: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", f"cart.experiments.{name}", *SMALL,
                           f"hydra.run.dir={tmp_path / 'out'}", *overrides],
                          cwd=ROOT, capture_output=True, text=True, timeout=900)


def last_json(result: subprocess.CompletedProcess) -> dict:
    assert result.returncode == 0, result.stderr[-3000:]
    return json.loads(result.stdout.strip().splitlines()[-1])


def rows(path) -> list[dict]:
    with open(path) as f:
        return list(csv.DictReader(f))


def untrained_checkpoint(tmp_path, *overrides: str):
    cfg = compose("study", *SMALL, *overrides)
    library = build_library(OmegaConf.to_object(cfg.tss))
    path = tmp_path / "model.pt"
    save_model(path, build_model(cfg, library), OmegaConf.masked_copy(cfg, RECORDED), {})
    return path


def test_dq_vibration_writes_runs_plot_and_correlation(tmp_path):
    out = last_json(study("dq_vibration", tmp_path, "study.speeds=[0.4]", "study.offsets=[0.0,0.04]",
                          "study.seeds=1", "study.duration=2.0"))
    assert out["runs"] == 2 and -1.0 <= out["r_dq_vibration"] <= 1.0
    runs = rows(tmp_path / "out" / "runs.csv")
    assert [float(r["dq"]) for r in runs] == [0.0, 0.04] and all(float(r["angular_rate_var"]) > 0 for r in runs)
    assert (tmp_path / "out" / "vibration_vs_dq.png").stat().st_size > 0
    assert "Pearson r" in (tmp_path / "out" / "summary.md").read_text()


def test_success_vs_difficulty_tables_every_terrain_and_level(tmp_path):
    out = last_json(study("success_vs_difficulty", tmp_path, "eval.terrains=[rough,slope_up]",
                          "eval.difficulties=[0.2,0.8]", "eval.methods=[nominal,conservative]", "eval.trials=1",
                          "eval.max_decisions=2"))
    assert set(out["success_rate"]) == {"nominal", "conservative"}
    table = rows(tmp_path / "out" / "success_by_difficulty.csv")
    assert len(table) == 2 * 2 * 2 and all(0.0 <= float(r["success_rate"]) <= 1.0 for r in table)
    assert "### slope_up" in (tmp_path / "out" / "summary.md").read_text()
    assert (tmp_path / "out" / "success_vs_difficulty.png").stat().st_size > 0


def test_blind_phase_compares_runs_and_embeddings(tmp_path):
    ckpt = untrained_checkpoint(tmp_path, "experiment=blind_phase")
    out = last_json(study("blind_phase", tmp_path, f"ckpt={ckpt}", "study.sequences=2", "study.normal_decisions=2",
                          "study.blind_decisions=2", "study.max_decisions=8", "study.perplexity=3"))
    assert out["runs"] == 2 and 0 <= out["vibration_reduced"] <= 2 and 0 <= out["slip_reduced"] <= 2
    assert out["both_finished"] == 0 and out["time_ratio"] is None  # 3 s runs: nobody reaches the goal
    assert set(out["shift_ratio"]) == {"cart", "baseline"}
    assert len(rows(tmp_path / "out" / "runs.csv")) == 4
    for name in ("velocity_profile.png", "blind_metrics.png", "context_tsne.png", "summary.md"):
        assert (tmp_path / "out" / name).stat().st_size > 0


def test_snow_grass_assigns_contexts_along_the_paradox_course(tmp_path):
    course = ["terrain.start_length=0.6", "terrain.tile_length=1.0", "terrain.num_tiles=3"]
    ckpt = untrained_checkpoint(tmp_path, "experiment=snow_grass")
    out = last_json(study("snow_grass", tmp_path, f"ckpt={ckpt}", *course, "study.calibration_runs=1",
                          "study.calibration_decisions=8", "study.traversals=1", "study.traversal_decisions=16"))
    assert out["paradox_visits"] >= 1 and 0.0 <= out["agreement"]["full"] <= 1.0
    decisions = rows(tmp_path / "out" / "decisions.csv")
    assert {"snow", "grass", "paradox"} <= {r["tile"] for r in decisions}
    assert {r["assign_vision"] for r in decisions} <= {"snow", "grass"}
    assert (tmp_path / "out" / "assignment.png").stat().st_size > 0


def test_unknown_study_missing_checkpoint_and_empty_sweep_are_clear_errors(tmp_path):
    bad = subprocess.run([sys.executable, "-m", "cart.experiments", "teleport"], cwd=ROOT, capture_output=True,
                         text=True, timeout=120)
    assert bad.returncode == 2 and "allowed: dq_vibration" in bad.stderr
    scale = study("dq_vibration", tmp_path, "experiment=papr")
    assert scale.returncode == 2 and "experiment: unknown 'papr'" in scale.stderr and "paper" in scale.stderr
    missing = study("blind_phase", tmp_path)
    assert missing.returncode != 0 and "ckpt" in missing.stderr and "Traceback" not in missing.stderr
    gone = study("snow_grass", tmp_path, "ckpt=/nonexistent/model.pt")
    assert gone.returncode != 0 and "ckpt" in gone.stderr and "Traceback" not in gone.stderr
    no_offsets = study("dq_vibration", tmp_path, "study.offsets=[]")
    assert no_offsets.returncode != 0 and "study.offsets" in no_offsets.stderr and "Traceback" not in no_offsets.stderr
    (tmp_path / "sweep").mkdir()
    with pytest.raises(ConfigError, match="no finished runs"):
        collect(tmp_path / "sweep")
    empty = subprocess.run([sys.executable, "-m", "cart.experiments.sweep_summary", str(tmp_path / "sweep")],
                           cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert empty.returncode == 2 and "no finished runs" in empty.stderr


def test_paper_scale_composes_for_training_and_studies():
    cfg = compose("train", "experiment=paper")
    assert (cfg.task.image_height, cfg.task.image_width, cfg.eval.trials) == (360, 640, 100)
    assert cfg.robot.name == "anymal"
    cfg = compose("study", "experiment=[success_vs_difficulty,paper]")
    assert cfg.study.name == "success_vs_difficulty" and cfg.eval.trials == 100
    assert list(cfg.eval.terrains) == ["boxes", "rough", "slope_up", "slope_down"]


def test_dispatcher_names_the_run_directory_after_the_study(tmp_path):
    result = subprocess.run([sys.executable, "-m", "cart.experiments", "dq_vibration", "study.speeds=[0.4]",
                             "study.offsets=[0.0]", "study.seeds=1", "study.duration=0.5", "study.workers=1"],
                            cwd=tmp_path, capture_output=True, text=True, timeout=300)
    out = last_json(result)
    assert (tmp_path / "outputs" / "experiments" / "dq_vibration") in Path(out["dir"]).parents
    assert (Path(out["dir"]) / "runs.csv").exists()
