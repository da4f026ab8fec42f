"""What keys a stored trial: the config's fingerprint for every method, plus, for a model-based
one, its file's weights and the whole decision rule it runs."""

from __future__ import annotations

import json
import subprocess
import sys

import torch
from conftest import ROOT, compose
from omegaconf import OmegaConf

from cart.eval.trial_store import fingerprint, model_digests
from cart.modules.build import build_model
from cart.modules.model_io import RECORDED, save_model, set_selection, weights_digest
from cart.tss import build_library

TINY = ["terrain=rough", "tss.alphas=[0.6,0.8,1.0,1.2]", "tss.dhs=[-0.04,0.0,0.04]", "tss.seq_len=1",
        "task.image_height=24", "task.image_width=32"]
OWN_RULE = ":margin=0:no_hold:fall_cost=5:speedup_after=1:speedup_cost=0"  # a fresh model's, in field order


def _saved_model(path, constant: float | None = None):
    cfg = compose("train", *TINY)
    model = build_model(cfg, build_library(OmegaConf.to_object(cfg.tss)))
    if constant is not None:
        torch.nn.init.constant_(next(model.scorer.parameters()), constant)
    save_model(path, model, OmegaConf.masked_copy(cfg, RECORDED), {})
    return path


def test_an_override_keys_model_trials_but_not_the_baselines(tmp_path):
    ckpt = _saved_model(tmp_path / "model.pt")
    cfg = compose("evaluate", *TINY, f"ckpt={ckpt}", "eval.methods=[nominal,cart]")
    plain_fp, plain = fingerprint(cfg), model_digests(cfg)
    assert plain == {"cart": weights_digest(ckpt) + OWN_RULE}  # the baselines' keys are the fingerprint alone
    cfg.eval.margin = 0.05
    assert fingerprint(cfg) == plain_fp  # nominal's trials are reused under any margin
    assert model_digests(cfg)["cart"].endswith(":margin=0.05:no_hold:fall_cost=5:speedup_after=1:speedup_cost=0")
    cfg.eval.hold = True  # hysteresis changes CART's trials, not the baselines'
    cfg.eval.fall_gate = 0.3  # so does the fall gate
    cfg.eval.fall_cost = 20.0  # and a decision-time fall price
    assert fingerprint(cfg) == plain_fp and model_digests(cfg)["cart"].endswith(
        ":margin=0.05:hold:gate=0.3:fall_cost=20:speedup_after=1:speedup_cost=0")
    cfg.eval.speedup_after = 2  # so does the speed-up delay
    cfg.eval.speedup_cost = 0.02  # the speed-up cost
    cfg.eval.max_alpha_step = 0.2  # and the alpha step limit
    assert fingerprint(cfg) == plain_fp and model_digests(cfg)["cart"].endswith(
        ":fall_cost=20:speedup_after=2:speedup_cost=0.02:max_alpha_step=0.2")
    cfg.eval.methods = ["nominal", "cart", "look_only"]
    cfg.eval.look_commands = {"ice": [0.6, 0.0]}  # look_only's table keys its trials alone
    looked = model_digests(cfg)["look_only"]
    cfg.eval.look_commands = {"ice": [0.8, 0.0]}
    assert fingerprint(cfg) == plain_fp and model_digests(cfg)["look_only"] != looked == "looks:ice=0.6/+0"


def test_a_stored_rule_keys_as_the_same_rule_given_as_an_override(tmp_path):
    ckpt = _saved_model(tmp_path / "model.pt")
    overridden = compose("evaluate", *TINY, f"ckpt={ckpt}", "eval.methods=[cart]", "eval.fall_cost=10",
                         "eval.speedup_after=3")
    before, weights = model_digests(overridden)["cart"], weights_digest(ckpt)
    set_selection(ckpt, {"margin": 0.0, "hold": False, "fall_cost": 10.0, "speedup_after": 3, "speedup_cost": 0.0,
                         "max_alpha_step": None, "chosen_on": "validation"})
    plain = compose("evaluate", *TINY, f"ckpt={ckpt}", "eval.methods=[cart]")
    assert weights_digest(ckpt) == weights  # the file changed, what its trials key on did not
    assert model_digests(plain)["cart"] == before
    assert model_digests(overridden)["cart"] == before  # an override equal to the stored rule changes nothing
    other = _saved_model(tmp_path / "other.pt", constant=0.5)
    assert weights_digest(other) != weights  # other weights, other trials


def _evaluate(tmp_path, *overrides: str):
    return subprocess.run([sys.executable, "-m", "cart.evaluate", *TINY, "eval.trials=1", "eval.max_decisions=2",
                           "eval.workers=1", "eval.methods=[cart]", f"hydra.run.dir={tmp_path / 'eval'}", *overrides],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)


def test_trials_driven_with_a_rule_resume_once_it_is_stored(tmp_path):
    ckpt = _saved_model(tmp_path / "model.pt")
    result = _evaluate(tmp_path, f"ckpt={ckpt}", "eval.margin=0.05")
    assert result.returncode == 0, result.stderr[-3000:]
    set_selection(ckpt, {"margin": 0.05, "hold": False})
    result = _evaluate(tmp_path, f"ckpt={ckpt}")
    assert result.returncode == 0, result.stderr[-3000:]
    lines = (tmp_path / "eval" / "trials.jsonl").read_text().splitlines()
    assert len(lines) == 1 and json.loads(lines[0])["model"].endswith(":margin=0.05:no_hold:fall_cost=5:"
                                                                        "speedup_after=1:speedup_cost=0")
    set_selection(ckpt, {"margin": 0.1, "hold": False})  # another stored rule drives again
    result = _evaluate(tmp_path, f"ckpt={ckpt}")
    assert result.returncode == 0, result.stderr[-3000:]
    assert len((tmp_path / "eval" / "trials.jsonl").read_text().splitlines()) == 2


def test_a_rule_stored_in_this_process_is_the_one_its_next_trials_run(tmp_path):
    from cart.eval.checkpoints import load_checkpoint

    ckpt = str(_saved_model(tmp_path / "model.pt"))
    assert load_checkpoint(ckpt).margin == 0.0 and load_checkpoint(ckpt) is load_checkpoint(ckpt)  # one load
    set_selection(ckpt, {"margin": 0.5, "hold": True})  # as train.py stores the margin before its final evaluation
    assert load_checkpoint(ckpt).margin == 0.5 and load_checkpoint(ckpt).hold
