"""Every bad value is refused before any work: one line naming the key, exit status 2."""

from __future__ import annotations

import subprocess
import sys

import pytest
from conftest import ROOT

SMALL = ["task.image_height=24", "task.image_width=32", "tss.seq_len=1"]


def run(module: str, *overrides: str, cwd=ROOT) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", module, *overrides], cwd=cwd, capture_output=True, text=True,
                          timeout=300)


@pytest.mark.parametrize(("module", "overrides", "needle"), [
    ("cart.sim.walk", ["difficulty=abc"], "difficulty='abc': must be a number"),
    ("cart.evaluate", ["difficulty=abc"], "difficulty='abc': must be a number"),
    ("cart.generate", ["difficulty=abc"], "difficulty='abc': must be a number"),
    ("cart.train", ["data.val_fraction=0"], "data.val_fraction"),
    ("cart.train", ["data.batch_size=0"], "data.batch_size"),
    ("cart.generate", ["task.image_height=0"], "task.image_height"),
    ("cart.sim.walk", ["physics.timestep=-0.001"], "physics.timestep"),
    ("cart.generate", ["physics.control_substeps=0"], "physics.control_substeps"),
    ("cart.generate", ["tss.seq_len=100"], "tss.seq_len=100"),
    ("cart.train", ["model.ext_dropout=1.5"], "model.ext_dropout"),
    ("cart.train", ["trainer.max_epochs=-1"], "trainer.max_epochs"),
    ("cart.generate", ["data.workers=0"], "data.workers"),
    ("cart.generate", ["tss.decision_dt=0.41"], "tss.decision_dt"),
    ("cart.generate", ["physics.timestep=abc"], "physics.timestep"),  # typed: refused while composing
    ("cart.sim.walk", ["data.batch_size=4"], "data"),  # a key the command does not have
    ("cart.train", ["model.loss.standardise=weird"], "model.loss.standardise='weird'"),
    ("cart.train", ["model.scorer.hidden=abc"], "model: cannot build"),
    ("cart.train", ["falls.window=0"], "falls.window=0"),
    ("cart.train", ["aggregate.rule.speedup_after=0"], "aggregate.rule.speedup_after=0"),
    ("cart.train", ["aggregate.rule.hold=3"], "aggregate.rule.hold=3"),
    ("cart.train", ["aggregate.paradox_rate=1.5"], "aggregate.paradox_rate=1.5"),
    ("cart.generate", ["data.fall_window=-1"], "data.fall_window=-1"),
    ("cart.evaluate", ["eval.fall_gate=1.5"], "eval.fall_gate=1.5"),
    ("cart.evaluate", ["eval.fall_cost=-1"], "eval.fall_cost=-1"),
    ("cart.evaluate", ["eval.speedup_after=0"], "eval.speedup_after=0"),
    ("cart.evaluate", ["eval.speedup_cost=-0.1"], "eval.speedup_cost=-0.1"),
    ("cart.evaluate", ["eval.max_alpha_step=0"], "eval.max_alpha_step=0"),
])
def test_bad_value_is_one_line_with_status_2(module, overrides, needle, tmp_path):
    if module == "cart.train":
        module = "train"  # the top-level script's module
    common = SMALL[:2] if module == "cart.sim.walk" else [*SMALL, f"data.root={tmp_path}"]
    result = run(module, *common, f"hydra.run.dir={tmp_path / 'run'}", *overrides)
    assert result.returncode == 2, result.stderr[-2000:]
    lines = [line for line in result.stderr.strip().splitlines() if line]
    assert len(lines) == 1 and needle in lines[0], result.stderr[-2000:]
    assert not list(tmp_path.glob("*/shard_*"))  # refused before any labelling
    assert not (tmp_path / "run" / ".hydra").exists()  # and before any run record


def test_more_workers_than_cores_warns_but_runs(tmp_path):
    result = run("cart.generate", *SMALL, "terrain=flat", "tss.dhs=[0.0]", "data.num_samples=1", "data.shard_size=1",
                 "data.max_decisions=1", "data.workers=64", f"data.root={tmp_path}", f"hydra.run.dir={tmp_path / 'r'}")
    assert result.returncode == 0, result.stderr[-2000:]
    assert "warning: data.workers=64 exceeds this machine's" in result.stderr


def test_train_refuses_to_replace_a_finished_run(tmp_path):
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    (run_dir / "model.pt").write_bytes(b"weights of a finished run")
    (run_dir / "metrics.json").write_text("{}")
    before = {p: p.read_bytes() for p in run_dir.rglob("*") if p.is_file()}
    result = run("train", *SMALL, f"data.root={tmp_path}", f"hydra.run.dir={run_dir}", "debug=fdr")
    assert result.returncode == 2 and "holds a finished run" in result.stderr and "overwrite=true" in result.stderr
    after = {p: p.read_bytes() for p in run_dir.rglob("*") if p.is_file() and p.suffix != ".log"}
    assert after == before
