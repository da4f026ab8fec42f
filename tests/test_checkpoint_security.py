"""A checkpoint is data: crafted files build nothing, run nothing, and are refused in one line."""

from __future__ import annotations

import subprocess
import sys

import pytest
import torch
from conftest import ROOT, compose
from omegaconf import OmegaConf

from cart.modules.build import build_model
from cart.modules.model_io import RECORDED, CheckpointError, check_compatible, load_model, save_model
from cart.tss import build_library

SMALL = ["task.image_height=24", "task.image_width=32", "tss.seq_len=1"]
WRITER = {"_target_": "pathlib.Path.write_text",
          "_args_": [{"_target_": "pathlib.Path", "_args_": ["pwned.txt"]}, "x"]}


def _saved(tmp_path, *overrides: str):
    cfg = compose("train", *SMALL, *overrides)
    library = build_library(OmegaConf.to_object(cfg.tss))
    path = tmp_path / "model.pt"
    save_model(path, build_model(cfg, library), OmegaConf.masked_copy(cfg, RECORDED), {"val/regret": 0.5})
    return path, cfg, library


def _evaluate(cwd, ckpt, *extra: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cart.evaluate", "eval.methods=[cart]", "eval.trials=1",
                           f"ckpt={ckpt}", *SMALL, f"hydra.run.dir={cwd / 'run'}", *extra],
                          cwd=cwd, capture_output=True, text=True, timeout=300,
                          env={"PYTHONPATH": str(ROOT), **__import__("os").environ})


def test_round_trip_keeps_scores_and_records_the_world(tmp_path):
    path, cfg, library = _saved(tmp_path)
    model, card = load_model(path)
    assert card.robot == "anymal" and card.library_hash == library.content_hash
    assert card.image_size == [24, 32] and card.scan_size == 128 and card.proprio_shape[0] == 20
    fresh = build_model(cfg, library)
    fresh.load_state_dict(torch.load(path, weights_only=True)["state_dict"])
    fresh.eval()
    batch = {"rgbd": torch.rand(2, 4, 24, 32), "height_scan": torch.rand(2, 128), "proprio": torch.rand(2, 20, 57)}
    assert torch.allclose(model(batch), fresh(batch))


def test_a_checkpoint_of_the_earlier_format_still_loads(tmp_path):
    path, *_ = _saved(tmp_path)
    blob = torch.load(path, weights_only=True)
    old = tmp_path / "old.pt"
    torch.save({"state_dict": blob["state_dict"], "config": blob["config"], "metrics": {}}, old)
    model, card = load_model(old)
    assert card.robot == "anymal" and model.margin == 0.0 and "optimizer" in blob["config"]["model"]


@pytest.mark.parametrize("where", ["model", "config"])
def test_a_crafted_target_writes_nothing_and_is_refused(tmp_path, where):
    path, *_ = _saved(tmp_path)
    blob = torch.load(path, weights_only=True)
    if where == "model":
        blob["model"]["visual"] = WRITER
    else:  # the earlier format, which had only the config
        blob = {"state_dict": blob["state_dict"], "config": blob["config"], "metrics": {}}
        blob["config"]["model"]["visual"] = WRITER
    evil = tmp_path / "evil.pt"
    torch.save(blob, evil)
    result = _evaluate(tmp_path, evil)
    assert result.returncode == 2
    assert not (tmp_path / "pwned.txt").exists() and not (ROOT / "pwned.txt").exists()
    assert "Traceback" not in result.stderr and len(result.stderr.strip().splitlines()) == 1
    assert "pathlib.Path.write_text" in result.stderr and "refused" in result.stderr


@pytest.mark.parametrize(("tamper", "needle"), [
    (lambda b: b["model"].update(_target_="builtins.exec"), "model._target_"),
    (lambda b: b["model"]["scorer"].update(hidden={"_target_": "os.system"}), "model.scorer.hidden"),
    (lambda b: b["model"]["scorer"].update(evil=1), "model.scorer.evil"),
    (lambda b: b["model"]["mesh"].update(in_dim="${oc.env:HOME}"), "interpolation"),
    (lambda b: b["model"].update(loss={"kind": "listwise", "fn": "os.system"}), "model.loss.fn"),
    (lambda b: b["card"]["tss"].update(alphas="rm -rf"), "tss"),
])
def test_anything_but_names_and_numbers_is_refused(tmp_path, tamper, needle):
    path, *_ = _saved(tmp_path)
    blob = torch.load(path, weights_only=True)
    tamper(blob)
    torch.save(blob, path)
    with pytest.raises(CheckpointError, match=needle.replace("$", r"\$").replace("{", r"\{")):
        load_model(path)


def test_foreign_and_damaged_files_are_one_line_without_unsafe_advice(tmp_path):
    rand = tmp_path / "random.pt"
    rand.write_bytes(bytes(range(256)) * 40)
    lightning_like = tmp_path / "last.ckpt"
    torch.save({"epoch": 1, "state_dict": {}, "pytorch-lightning_version": "2.5"}, lightning_like)
    for path, needle in ((rand, "not a readable CART model.pt"), (lightning_like, "Lightning checkpoint")):
        result = _evaluate(tmp_path, path)
        assert result.returncode == 2 and needle in result.stderr, result.stderr
        assert "weights_only=False" not in result.stderr and "Traceback" not in result.stderr
        assert len(result.stderr.strip().splitlines()) == 1


def test_a_model_of_another_world_is_refused(tmp_path):
    path, cfg, library = _saved(tmp_path)
    _, card = load_model(path)
    trot = "cart.sim.control.trot.TrotController"
    assert card.controller == trot
    ok = dict(robot="anymal", library=library, image_size=[24, 32], scan_size=128, proprio_window=20, path=path,
              controller=trot)
    check_compatible(card, **ok)
    other = build_library(OmegaConf.to_object(compose("train", "tss.seq_len=2").tss))
    for change, needle in (({"robot": "go2"}, "robot"), ({"image_size": [72, 128]}, "image"),
                           ({"library": other}, "library hash"),
                           ({"controller": "cart.sim.control.onnx_policy.OnnxPolicyController"}, "controller")):
        with pytest.raises(CheckpointError, match=needle):
            check_compatible(card, **{**ok, **change})
    result = _evaluate(tmp_path, path, "robot=go2")
    assert result.returncode == 2 and "robot = anymal" in result.stderr and "go2" in result.stderr
