"""CART model and training: configs compose, ablations do what they say, training runs."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch
from conftest import CONF, ROOT, compose
from omegaconf import OmegaConf

from cart.modules.build import build_model
from cart.modules.fusion import AttentionFusion, ConcatFusion
from cart.modules.model_io import load_model
from cart.tss import build_library

ABLATIONS = sorted(p.stem for p in (CONF / "ablation").glob("*.yaml"))
EXPERIMENTS = sorted(p.stem for p in (CONF / "experiment").glob("*.yaml"))
TINY = ["terrain=flat", "tss.alphas=[0.6,0.8,1.0,1.2]", "tss.dhs=[0.0,0.04]", "tss.seq_len=2",
        "data.shard_size=3", "data.num_samples=6", "data.max_decisions=3", "data.workers=1", "data.batch_size=4",
        "task.image_height=24", "task.image_width=32", "logger=csv"]


def test_required_ablations_exist():
    assert {"no_vision", "no_mesh", "no_proprio", "no_attention", "single_step", "no_ext_dropout"} <= set(ABLATIONS)


@pytest.mark.parametrize("name", EXPERIMENTS)
def test_every_experiment_changes_the_training_setup(name):
    """Each named setup composes with every value set, and differs from the defaults where its
    file says (an experiment whose keys never reach the config would pass a compose-only test)."""
    import yaml

    base, cfg = compose("train"), compose("train", f"experiment={name}")
    OmegaConf.to_container(cfg, resolve=False, throw_on_missing=True)
    spec = yaml.safe_load((CONF / "experiment" / f"{name}.yaml").read_text())
    for key, value in spec.items():
        if key in ("defaults", "tags") or not isinstance(value, dict):
            continue
        for sub, v in value.items():
            if not isinstance(v, dict):
                assert OmegaConf.select(cfg, f"{key}.{sub}") == v, f"{name}: {key}.{sub}"
    for entry in spec.get("defaults", []):  # e.g. {"override /robot": "anymal"}
        if isinstance(entry, str):  # another experiment this one extends (tested as itself)
            assert entry in EXPERIMENTS, f"{name}: {entry}"
            continue
        ((key, option),) = entry.items()
        group = key.removeprefix("override /")
        if "name" in cfg[group]:
            assert cfg[group].name == option, f"{name}: {group}"
        else:  # e.g. controller: the option's class
            assert cfg[group]._target_ == compose("train", f"{group}={option}")[group]._target_, f"{name}: {group}"
    assert OmegaConf.to_container(cfg, resolve=False) != OmegaConf.to_container(base, resolve=False)


def _model(*overrides: str):
    cfg = compose("train", *overrides)
    return build_model(cfg, build_library(OmegaConf.to_object(cfg.tss)))


@pytest.mark.parametrize("name", ABLATIONS)
def test_ablation_changes_the_model_as_named(name):
    full, model = _model(), _model(f"ablation={name}")
    present = {k: getattr(model, k) is not None for k in ("visual", "mesh", "proprio")}
    expected = {
        "no_vision": {"visual": False, "mesh": True, "proprio": True},
        "no_mesh": {"visual": True, "mesh": False, "proprio": True},
        "no_proprio": {"visual": True, "mesh": True, "proprio": False},
        "blind": {"visual": False, "mesh": False, "proprio": True},
    }.get(name, {"visual": True, "mesh": True, "proprio": True})
    assert present == expected
    extero = int(present["visual"]) + int(present["mesh"])
    assert model.context_dim == 256 * (extero > 0) + 256 * present["proprio"]  # [c_t; z_p] from what is there
    if model.fusion is not None:
        assert isinstance(model.fusion, ConcatFusion if name == "no_attention" else AttentionFusion)
        if isinstance(model.fusion, AttentionFusion):
            assert len(model.fusion.inputs) == extero
    assert model.sequences.shape[1] == (1 if name == "single_step" else full.sequences.shape[1])
    assert model.ext_dropout == (0.0 if name in ("no_ext_dropout", "blind") else full.ext_dropout)


def test_masking_exteroception_zeroes_the_fused_context():
    model = _model().eval()
    batch = {"rgbd": torch.rand(2, 4, 24, 32), "height_scan": torch.randn(2, 128), "proprio": torch.randn(2, 20, 57)}
    with torch.no_grad():
        seen, blind = model.context(batch), model.context(batch, mask_exteroception=True)
        partly = model.context(batch, mask_exteroception=torch.tensor([True, False]))
    assert seen.shape == (2, 512)
    assert torch.all(blind[:, :256] == 0) and torch.equal(blind[:, 256:], seen[:, 256:])
    assert torch.equal(partly[1], seen[1]) and torch.all(partly[0, :256] == 0)
    assert model(batch).shape == (2, model.sequences.shape[0])


def run_train(tmp: Path, *overrides: str, flags: tuple[str, ...] = (), data: Path | None = None
              ) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "train.py", *flags, *TINY, f"data.root={data or tmp / 'data'}", *overrides],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)


def last_json(result: subprocess.CompletedProcess) -> dict:
    assert result.returncode == 0, result.stderr[-3000:]
    return json.loads(result.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def tiny_data(tmp_path_factory) -> Path:
    """One data root for the ablation runs: a dataset lives under its config hash, so an ablation
    that changes no data key reuses the first one's (single_step's library labels its own)."""
    return tmp_path_factory.mktemp("tiny_data")


@pytest.mark.parametrize("name", ["none", *ABLATIONS])
def test_fast_dev_run_for_each_ablation(name, tmp_path, tiny_data):
    ablation = [] if name == "none" else [f"ablation={name}"]
    out = last_json(run_train(tmp_path, "debug=fdr", f"hydra.run.dir={tmp_path / 'run'}", *ablation, data=tiny_data))
    assert math.isfinite(out["val/regret"])
    # the saved model is the ablation's: rebuilt from the file, it has exactly the encoders named
    saved, _ = load_model(tmp_path / "run" / "model.pt")
    built = _model(*TINY, *ablation)
    for part in ("visual", "mesh", "proprio", "fusion"):
        assert (getattr(saved, part) is None) == (getattr(built, part) is None), part
    assert saved.sequences.shape == built.sequences.shape


def test_checkpoint_loads_weights_only_and_training_resumes(tmp_path):
    first = tmp_path / "first"
    last_json(run_train(tmp_path, "debug=default", "trainer.max_epochs=2", f"hydra.run.dir={first}"))
    blob = torch.load(first / "model.pt", weights_only=True)
    assert set(blob) == {"format", "state_dict", "model", "card", "config", "metrics"}
    model, card = load_model(first / "model.pt")
    assert card.robot == "anymal" and model.sequences.shape[1] == 2
    assert card.metrics["val/regret"] == json.loads((first / "metrics.json").read_text())["val/regret"]
    ckpt = torch.load(first / "checkpoints" / "last.ckpt", weights_only=True)
    assert ckpt["epoch"] == 1
    resumed = tmp_path / "resumed"
    last = first / "checkpoints" / "last.ckpt"
    last_json(run_train(tmp_path, "debug=default", "trainer.max_epochs=4", f"ckpt_path={last}",
                        f"hydra.run.dir={resumed}"))
    assert torch.load(resumed / "checkpoints" / "last.ckpt", weights_only=True)["epoch"] == 3


def test_training_logs_closed_loop_metrics_and_ends_with_the_evaluation(tmp_path):
    run = tmp_path / "run"
    out = last_json(run_train(tmp_path, "debug=default", f"hydra.run.dir={run}"))
    assert set(out["evaluation"]["success_rate"]) == {"nominal", "oracle", "cart"}
    for name in ("results.csv", "summary.md", "success_vs_difficulty.png", "result.json"):
        assert (run / "evaluation" / name).stat().st_size > 0
    logged = (next(run.rglob("metrics.csv"))).read_text().splitlines()[0].split(",")
    for epochwise in ("closed_loop/success_rate/cart", "closed_loop/angular_rate_var/nominal",
                      "closed_loop_final/avg_improvement/nominal"):
        assert epochwise in logged


def test_the_whole_pipeline_runs_over_the_onnx_policy(tmp_path):
    """Generate, train, evaluate with controller=onnx_policy (no dh axis); the model records the
    controller and is refused over the trot."""
    run = tmp_path / "run"
    over = ("robot=go2_mjcf", "controller=onnx_policy", "tss.dhs=[0.0]")
    out = last_json(run_train(tmp_path, "debug=default", *over, f"hydra.run.dir={run}"))
    assert set(out["evaluation"]["success_rate"]) == {"nominal", "oracle", "cart"}
    _, card = load_model(run / "model.pt")
    assert card.robot == "go2_mjcf" and card.controller.endswith("OnnxPolicyController")
    result = subprocess.run([sys.executable, "-m", "cart.evaluate", f"ckpt={run / 'model.pt'}", "robot=go2_mjcf",
                             *TINY[:4], "tss.dhs=[0.0]", "task.image_height=24", "task.image_width=32",
                             f"hydra.run.dir={tmp_path / 'ev'}"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert result.returncode == 2 and "controller._target_" in result.stderr, result.stderr[-2000:]


def test_missing_checkpoint_is_a_clear_error(tmp_path):
    result = run_train(tmp_path, "debug=fdr", "ckpt_path=/nonexistent/last.ckpt", f"hydra.run.dir={tmp_path / 'r'}")
    assert result.returncode != 0 and "ckpt_path" in result.stderr and "Traceback" not in result.stderr


@pytest.mark.slow
def test_short_training_beats_random_and_nominal_on_held_out_episodes(tmp_path):
    """Default library (K = 46) on rough ground; held-out = validation episodes."""
    result = subprocess.run(
        [sys.executable, "train.py", "terrain=rough", "data.num_samples=256", "data.workers=2", "trainer.max_epochs=30",
         "logger=csv", "callbacks.progress_bar=null", "final_eval=false", f"data.root={tmp_path / 'data'}",
         f"hydra.run.dir={tmp_path / 'run'}"],
        cwd=ROOT, capture_output=True, text=True, timeout=1200)
    out = last_json(result)
    assert out["test/regret"] < out["test/random_regret"]
    assert out["test/regret"] < out["test/nominal_regret"]


@pytest.mark.slow
def test_multirun_sweep_over_sequence_length_with_joblib(tmp_path):
    result = run_train(tmp_path, "debug=fdr", "hydra/launcher=joblib", "hydra.launcher.n_jobs=2", "tss.seq_len=1,2",
                       f"hydra.sweep.dir={tmp_path / 'sweep'}", flags=("-m",))
    assert result.returncode == 0, result.stderr[-3000:]
    runs = sorted((tmp_path / "sweep").glob("*/model.pt"))
    assert len(runs) == 2
    lengths = {torch.load(p, weights_only=True)["config"]["tss"]["seq_len"] for p in runs}
    assert lengths == {1, 2}
    # the sweep-summary callback tabulated both runs, with the swept key as a column
    table = (tmp_path / "sweep" / "sweep_summary.csv").read_text().splitlines()
    assert len(table) == 3 and "tss.seq_len" in table[0] and "val/regret" in table[0]


def test_fall_aware_model_chooses_its_margin_on_validation_courses(tmp_path):
    run = tmp_path / "run"
    out = last_json(run_train(tmp_path, "debug=default", f"hydra.run.dir={run}", "model.loss.standardise=robust",
                              "model.loss.fall_weight=1.0", "model.loss.gain_weight=1.0",
                              "selection.margins=[0.0,0.5]", "selection.trials=1", "final_eval=false",
                              "callbacks.closed_loop=null"))
    assert out["selection/margin"] in (0.0, 0.5)
    model, card = load_model(run / "model.pt")
    assert model.heads and card.selection["chosen_on"] == "validation"
    assert model.margin == card.selection["margin"] and len(card.selection["table"]) == 2
    assert card.selection["hold"] is False and model.hold is False  # chosen against the nominal, stored so
    for metric in ("val/fall_regret", "val/choice_falls", "val/nominal_falls", "test/regret"):
        assert metric in out
    runs = sorted(p.name for p in (run / "selection").iterdir())
    assert runs == ["margin.json", "margin_0", "margin_0.5"]
    trials = (run / "selection" / "margin_0" / "trials.jsonl").read_text().splitlines()
    assert trials and all('"method": "cart"' in line for line in trials)
    # resumed with another config, the stored table is refused before any work, and kept
    model_bytes = (run / "model.pt").read_bytes()
    refused = run_train(tmp_path, "debug=default", f"hydra.run.dir={run}", "model.loss.standardise=robust",
                        "model.loss.fall_weight=1.0", "model.loss.gain_weight=1.0", "selection.margins=[0.0,0.5]",
                        "selection.trials=1", "final_eval=false", "callbacks.closed_loop=null", "resume=true",
                        "aggregate.samples=7")
    assert refused.returncode == 2 and "selection.margins:" in refused.stderr and "margin_0" in refused.stderr
    assert (run / "selection" / "margin_0" / "trials.jsonl").read_text().splitlines() == trials
    assert (run / "model.pt").read_bytes() == model_bytes


AGGREGATE = ["debug=default", "aggregate.rounds=2", "aggregate.samples=3", "aggregate.epochs=1",
             "aggregate.val_trials=1", "final_eval=false", "callbacks.closed_loop=null", "test=false"]


def test_the_whole_training_is_bit_identical_for_a_seed_whatever_the_workers(tmp_path):
    """Labelling, fall heads, an aggregation round and the margin chosen on validation: two runs of
    one seed, labelled by one and by two workers into data roots of their own, end in the same
    weights and the same stored rule; another seed does not (a retrain must reproduce a model)."""
    recipe = ("debug=default", "model.loss.fall_weight=1.0", "model.loss.gain_weight=1.0",
              "aggregate.rounds=1", "aggregate.samples=3", "aggregate.epochs=1", "aggregate.val_trials=1",
              "selection.margins=[0.0,0.5]", "selection.trials=1", "final_eval=false", "callbacks.closed_loop=null")
    runs = {}
    for name, root, extra in (("one", "data", "data.workers=1"), ("two", "data_two", "data.workers=2"),
                              ("seed1", "data", "seed=1")):
        last_json(run_train(tmp_path, *recipe, extra, f"hydra.run.dir={tmp_path / name}", data=tmp_path / root))
        runs[name] = torch.load(tmp_path / name / "model.pt", weights_only=True)
    one, two, other = (runs[n]["state_dict"] for n in ("one", "two", "seed1"))
    assert all(torch.equal(one[k], two[k]) for k in one)
    assert runs["one"]["card"]["selection"] == runs["two"]["card"]["selection"]
    same = json.dumps(runs["one"]["metrics"], sort_keys=True) == json.dumps(runs["two"]["metrics"], sort_keys=True)
    assert same  # as text: a metric undefined on this tiny set is NaN in both, and NaN != NaN
    round_data = "aggregate/round_01/data/manifest.json"
    assert (tmp_path / "one" / round_data).read_text() == (tmp_path / "two" / round_data).read_text()
    assert not all(torch.equal(one[k], other[k]) for k in one)


@pytest.mark.slow
def test_aggregation_rounds_append_on_policy_samples_and_resume_after_a_kill(tmp_path):
    whole = tmp_path / "whole"
    out = last_json(run_train(tmp_path, *AGGREGATE, f"hydra.run.dir={whole}"))
    assert out["aggregate/samples"] == 6 + 2 * 3
    saved = json.loads((whole / "metrics.json").read_text())
    assert "aggregate/closed_loop/success_rate/cart" in saved and "aggregate/val/regret" in saved
    for r in (1, 2):
        manifest = json.loads((whole / "aggregate" / f"round_{r:02d}" / "data" / "manifest.json").read_text())
        assert manifest["samples"] == 3 and manifest["num_candidates"] > 1
        spec = json.loads((whole / "aggregate" / f"round_{r:02d}" / "data" / "config.json").read_text())["spec"]
        assert spec["aggregation"]["round"] == r and spec["aggregation"]["explore"] == 0.2
    metrics = (whole / "csv").rglob("metrics.csv")
    assert any("aggregate/closed_loop/success_rate/cart" in p.read_text() for p in metrics)
    # kill -9 during round 2's labelling, then resume=true: the same round-2 data as uninterrupted
    cut = tmp_path / "cut"
    args = [sys.executable, "train.py", *TINY, f"data.root={tmp_path / 'data'}", *AGGREGATE, f"hydra.run.dir={cut}"]
    proc = subprocess.Popen(args, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    deadline = time.time() + 400
    while time.time() < deadline and not (cut / "aggregate" / "round_02" / "data" / "config.json").exists():
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert (cut / "aggregate" / "round_01" / "round.json").exists()
    assert not (cut / "aggregate" / "round_02" / "round.json").exists()
    refused = run_train(tmp_path, *AGGREGATE, f"hydra.run.dir={cut}")
    assert refused.returncode == 2 and "resume=true" in refused.stderr
    last_json(run_train(tmp_path, *AGGREGATE, f"hydra.run.dir={cut}", "resume=true"))
    for r in (1, 2):
        name = f"aggregate/round_{r:02d}/data/manifest.json"
        assert (cut / name).read_text() == (whole / name).read_text()


@pytest.mark.slow
def test_fall_window_data_beside_the_base_and_in_aggregation_rounds(tmp_path):
    run = tmp_path / "run"
    out = last_json(run_train(tmp_path, *AGGREGATE, "terrain=hard4", "aggregate.rounds=1", "aggregate.fall_window=2",
                              "aggregate.val_trials=0", "falls.samples=3", "falls.window=3",
                              "falls.difficulty_range=[0.8,0.8]", f"hydra.run.dir={run}"))
    assert out["aggregate/samples"] == 6 + 3 + 3  # the base, the fall-window data and the round, all trained on
    falls = [d for d in (tmp_path / "data").iterdir()
             if json.loads((d / "config.json").read_text())["spec"]["data"].get("fall_window")]
    assert len(falls) == 1
    spec = json.loads((falls[0] / "config.json").read_text())["spec"]
    assert spec["data"]["fall_window"] == 3 and spec["data"]["difficulty_range"] == [0.8, 0.8]
    assert spec["course_stream"] == 2_000
    round_spec = json.loads((run / "aggregate" / "round_01" / "data" / "config.json").read_text())["spec"]
    assert round_spec["data"]["fall_window"] == 2 and round_spec["aggregation"]["round"] == 1
