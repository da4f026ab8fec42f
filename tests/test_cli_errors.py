from __future__ import annotations

import json
import subprocess
import sys

import pytest
from conftest import ROOT


def run_walk(*overrides: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cart.sim.walk", *overrides], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)


@pytest.mark.parametrize(("overrides", "needle"), [
    (["robot=nosuchbot"], "robot"),
    (["terrain=lava"], "terrain"),
    (["difficulty=1.5"], "difficulty"),
    (["duration=-1"], "duration"),
    (["robot=go2_mjcf", "robot.mjcf.path=/nonexistent/go2.xml"], "/nonexistent/go2.xml"),
    (["robot=go2_mjcf", "robot.mjcf.trunk_body=torso"], "robot.mjcf.trunk_body"),
    (["robot=go2_mjcf", "robot.mjcf.legs.FL.joints=[a,b,c]"], "robot.mjcf.legs.FL.joints"),
])
def test_bad_input_gives_one_clear_error(overrides, needle):
    result = run_walk(*overrides)
    assert result.returncode != 0
    assert "Traceback" not in result.stderr
    assert needle in result.stderr
    assert not result.stdout.strip()


def test_walk_demo_prints_one_json_line(tmp_path):
    result = run_walk("terrain=flat", "duration=2", f"hydra.run.dir={tmp_path}")
    assert result.returncode == 0, result.stderr
    lines = result.stdout.strip().splitlines()
    assert len(lines) == 1
    metrics = json.loads(lines[0])
    assert metrics["fell"] is False and metrics["distance"] > 0.5


@pytest.mark.slow
def test_walk_video_written(tmp_path):
    result = run_walk("terrain=flat", "duration=2", "video=true", f"hydra.run.dir={tmp_path}")
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "walk.mp4").stat().st_size > 10_000
