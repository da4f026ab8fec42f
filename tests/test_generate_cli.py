"""python -m cart.generate end to end: resume after SIGKILL, workers, bad input, corrupt shards."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from conftest import ROOT

from cart.data.datamodule import CartDataModule
from cart.data.shards import DatasetError

TINY = ["terrain=flat", "tss.alphas=[0.6,0.8,1.0,1.2]", "tss.dhs=[0.0,0.04]", "tss.seq_len=1",
        "data.shard_size=3", "data.max_decisions=4", "task.image_height=24", "task.image_width=32"]


def run_generate(*overrides: str, flags: tuple[str, ...] = (), timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cart.generate", *flags, *TINY, *overrides], cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout)


def summary(result: subprocess.CompletedProcess) -> dict:
    assert result.returncode == 0, result.stderr
    lines = result.stdout.strip().splitlines()
    assert len(lines) == 1
    return json.loads(lines[0])


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """An uninterrupted two-worker run of 4 shards."""
    root = tmp_path_factory.mktemp("ref")
    return summary(run_generate("data.num_samples=12", "data.workers=2", f"data.root={root}"))


def test_one_worker_gives_the_same_dataset_as_two(reference, tmp_path):
    out = summary(run_generate("data.num_samples=12", "data.workers=1", f"data.root={tmp_path}"))
    assert out["manifest_sha256"] == reference["manifest_sha256"]
    assert Path(out["dir"]).name == Path(reference["dir"]).name  # the directory is keyed by the config hash


def test_sigkill_then_rerun_gives_the_uninterrupted_dataset(reference, tmp_path):
    args = [sys.executable, "-m", "cart.generate", *TINY, "data.num_samples=12", "data.workers=1",
            f"data.root={tmp_path}"]
    proc = subprocess.Popen(args, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    deadline = time.time() + 300
    while time.time() < deadline and not list(tmp_path.glob("*/shard_00001.h5")):
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    directory = next(tmp_path.iterdir())
    assert not (directory / "manifest.json").exists()  # killed before the end
    out = summary(run_generate("data.num_samples=12", "data.workers=1", f"data.root={tmp_path}"))
    assert out["manifest_sha256"] == reference["manifest_sha256"]
    assert not list(directory.glob("*.tmp"))


@pytest.mark.parametrize(("overrides", "needle"), [
    (["tss.seq_len=0"], "tss.seq_len"),
    (["tss.alphas=[]"], "tss.alphas"),
    (["tss.alphas=[0.0,1.0]"], "tss.alphas"),
    (["cost.w_dq=0", "cost.w_track=0", "cost.w_effort=0"], "cost.w_dq"),
    (["cost.tracking=sideways"], "cost.tracking"),
    (["cost.w_rate=-1"], "cost.w_rate=-1"),
    (["data.root=/proc/cart-cannot-write"], "data.root"),
])
def test_bad_input_gives_one_clear_error(overrides, needle, tmp_path):
    result = run_generate("data.num_samples=3", f"data.root={tmp_path}", *overrides)
    assert result.returncode != 0
    assert needle in result.stderr and "Traceback" not in result.stderr


def test_directory_of_another_dataset_is_refused_and_kept(reference):
    directory = Path(reference["dir"])
    before = {p.name: p.stat().st_mtime_ns for p in directory.iterdir()}
    result = run_generate("data.num_samples=12", f"data.dir={directory}", "tss.dhs=[0.0]")
    assert result.returncode != 0 and "data.dir" in result.stderr and "config hash" in result.stderr
    assert {p.name: p.stat().st_mtime_ns for p in directory.iterdir()} == before


def test_corrupt_shard_is_named(reference, tmp_path):
    copy = tmp_path / "copy"
    copy.mkdir()
    for p in Path(reference["dir"]).iterdir():
        (copy / p.name).write_bytes(p.read_bytes())
    shard = copy / "shard_00002.h5"
    shard.write_bytes(shard.read_bytes()[: shard.stat().st_size // 2])
    with pytest.raises(DatasetError, match="shard_00002.h5"):
        CartDataModule(copy).setup()


def _copy(directory: Path, to: Path) -> Path:
    to.mkdir()
    for p in directory.iterdir():
        (to / p.name).write_bytes(p.read_bytes())
    return to


def _flip_a_cost(shard: Path) -> None:
    """One value of ``costs`` becomes 6e37, in place, as a flipped byte on disk would make it."""
    import h5py
    import numpy as np

    with h5py.File(shard, "r") as f:
        offset = f["costs"].id.get_offset()
    blob = bytearray(shard.read_bytes())
    blob[offset + 3] = 0x7E  # the exponent byte of the first float32
    shard.write_bytes(bytes(blob))
    with h5py.File(shard, "r") as f:
        assert not np.isclose(f["costs"][0, 0], 0.0) and abs(f["costs"][0, 0]) > 1e30


def test_a_flipped_byte_is_caught_on_load_and_regenerated_on_rerun(reference, tmp_path):
    copy = _copy(Path(reference["dir"]), tmp_path / "copy")
    _flip_a_cost(copy / "shard_00001.h5")
    with pytest.raises(DatasetError, match="shard_00001.h5"):
        CartDataModule(copy).setup()
    out = summary(run_generate("data.num_samples=12", "data.workers=1", f"data.dir={copy}"))
    assert out["manifest_sha256"] == reference["manifest_sha256"]  # regenerated, not adopted
    CartDataModule(copy).setup()


def test_an_unrecorded_shard_without_manifest_is_regenerated(reference, tmp_path):
    copy = _copy(Path(reference["dir"]), tmp_path / "copy")
    (copy / "manifest.json").unlink()
    _flip_a_cost(copy / "shard_00002.h5")
    result = run_generate("data.num_samples=12", "data.workers=1", f"data.dir={copy}")
    assert "shard_00002.h5" in result.stderr and "regenerating" in result.stderr
    assert summary(result)["manifest_sha256"] == reference["manifest_sha256"]


def test_a_folder_without_our_config_is_refused_untouched(reference, tmp_path):
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "shard_00000.h5").write_bytes(b"my own data")
    result = run_generate("data.num_samples=3", f"data.dir={foreign}")
    assert result.returncode == 2 and "not empty" in result.stderr and "Traceback" not in result.stderr
    assert [p.name for p in foreign.iterdir()] == ["shard_00000.h5"]
    assert (foreign / "shard_00000.h5").read_bytes() == b"my own data"
    broken = _copy(Path(reference["dir"]), tmp_path / "broken")
    (broken / "config.json").write_text("{not json")
    before = {p.name: p.read_bytes() for p in broken.iterdir()}
    result = run_generate("data.num_samples=12", f"data.dir={broken}")
    assert result.returncode == 2 and "config.json" in result.stderr and "corrupt" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert {p.name: p.read_bytes() for p in broken.iterdir()} == before


def test_a_damaged_image_chunk_met_while_reading_names_the_shard(reference, tmp_path):
    import h5py

    from cart.data.datamodule import LabelledRollouts, index_dataset

    copy = _copy(Path(reference["dir"]), tmp_path / "copy")
    shard = copy / "shard_00000.h5"
    with h5py.File(shard, "r") as f:
        start = f["rgb"].id.get_chunk_info(1).byte_offset
    blob = bytearray(shard.read_bytes())
    blob[start:start + 64] = bytes(64)  # zeros in the middle of a gzip stream
    shard.write_bytes(bytes(blob))
    _, rows, vocab = index_dataset(copy, verify=False)  # as if it broke after verification
    data = LabelledRollouts(copy, [(f, r) for f, r, _ in rows], vocab)
    with pytest.raises(DatasetError, match="shard_00000.h5: sample 1"):
        data[1]


def test_a_config_that_yields_no_sample_ends_with_the_reason(tmp_path):
    start = time.time()
    result = run_generate("data.num_samples=1", "data.shard_size=1", "data.workers=1", "data.warmup_decisions=60",
                          f"data.root={tmp_path}", timeout=300)
    assert result.returncode == 2 and "no sample in 5 episodes" in result.stderr
    assert "data.warmup_decisions" in result.stderr and "Traceback" not in result.stderr
    assert time.time() - start < 300
    result = run_generate("data.num_samples=1", "physics.timestep=0.05", f"data.root={tmp_path}")
    assert result.returncode == 2 and "physics.timestep" in result.stderr


@pytest.mark.slow
def test_multirun_jobs_through_submitit_local(reference, tmp_path):
    pytest.importorskip("hydra_plugins.hydra_submitit_launcher")
    result = run_generate("hydra/launcher=submitit_local", f"hydra.sweep.dir={tmp_path / 'sweep'}",
                          "data.num_samples=12", "data.workers=1", "data.num_jobs=2", "data.job=0,1",
                          f"data.root={tmp_path / 'data'}", flags=("-m",))
    assert result.returncode == 0, result.stderr
    directory = next((tmp_path / "data").iterdir())
    manifest = json.loads((directory / "manifest.json").read_text())
    assert len(manifest["shards"]) == 4
    ref_manifest = json.loads((Path(reference["dir"]) / "manifest.json").read_text())
    assert manifest == ref_manifest


def test_curriculum_subset_on_a_hand_example():
    from cart.data.datamodule import curriculum_subset

    difficulty = np.array([0.0, 0.1, 0.3, 0.6, 0.3])
    assert curriculum_subset(difficulty, 0, 3).tolist() == [0, 1]  # cap 0.2
    assert curriculum_subset(difficulty, 1, 3).tolist() == [0, 1, 2, 4]  # cap 0.4
    assert curriculum_subset(difficulty, 2, 3).tolist() == [0, 1, 2, 3, 4]
    assert curriculum_subset(difficulty, 0, 0).tolist() == [0, 1, 2, 3, 4]  # off


def test_a_curriculum_admits_the_easiest_training_samples_first(reference):
    dm = CartDataModule(reference["dir"], batch_size=4, curriculum_epochs=3)
    dm.setup()
    difficulty = dm.train_difficulty
    assert len(difficulty) == len(dm.train_set) and len(set(difficulty.tolist())) >= 2
    sizes = []
    for epoch in range(4):
        dm.trainer = SimpleNamespace(current_epoch=epoch)
        admitted = dm.train_dataloader().dataset
        sizes.append(len(admitted))
        cap = difficulty.min() + (difficulty.max() - difficulty.min()) * min(1.0, (epoch + 1) / 3)
        assert difficulty[admitted.indices].max() <= cap + 1e-6
    assert sizes == sorted(sizes) and sizes[0] < sizes[-1] == len(dm.train_set)


def test_the_rate_term_is_labelled_as_a_fourth_cost_column(tmp_path):
    import h5py

    out = summary(run_generate("data.num_samples=3", "data.workers=1", "cost.w_rate=1.0", f"data.root={tmp_path}"))
    with h5py.File(next(Path(out["dir"]).glob("*.h5"))) as f:
        terms, costs, fell = f["cost_terms"][:], f["costs"][:], f["fell"][:]
    assert terms.shape[-1] == 4 and (terms[..., 3] > 0).all()  # a walking trunk always rocks a little
    expected = terms @ np.array([1.0, 1.0, 0.2, 1.0]) + 5.0 * fell
    assert np.allclose(costs, expected, atol=1e-5)
