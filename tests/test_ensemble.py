# ruff: noqa: I001  (cart must be imported before mujoco)
"""Ensembles of trained models (cart.modules.ensemble, cart.ensemble): one decision from the
members' mean outputs, every member verified, usable wherever a model.pt is."""

from __future__ import annotations

import cart  # noqa: F401

import json
import shutil
import subprocess
import sys

import pytest
import torch

from cart.modules.model_io import CheckpointError, load_model, read_checkpoint, save_model, set_selection, \
    write_ensemble

from conftest import ROOT, SMALL, load_benchmark, observation_batch_for as _batch


@pytest.fixture
def two_models(tmp_path, trained_checkpoint):
    """The trained model and a copy whose scorer weights are shifted: two members that disagree."""
    first, second = tmp_path / "a" / "model.pt", tmp_path / "b" / "model.pt"
    first.parent.mkdir()
    second.parent.mkdir()
    shutil.copy(trained_checkpoint, first)
    model, _ = load_model(trained_checkpoint)
    with torch.no_grad():
        for p in model.scorer.parameters():
            p.add_(0.05 * torch.randn(p.shape, generator=torch.Generator().manual_seed(1)))
    blob = read_checkpoint(trained_checkpoint)
    save_model(second, model, blob["config"], blob["metrics"])
    return first, second


def test_the_ensemble_decides_on_its_members_mean_outputs(tmp_path, two_models):
    write_ensemble(tmp_path / "ens.json", list(two_models))
    ensemble, card = load_model(tmp_path / "ens.json")
    members = [load_model(p)[0] for p in two_models]
    batch = _batch(card)
    with torch.no_grad():
        outs = [m.predict(m.context(batch)) for m in members]
        chosen, out = ensemble.choose(ensemble.context(batch), 0.0)
    assert ensemble.context(batch).shape[-1] == 2 * members[0].context_dim
    torch.testing.assert_close(out["advantage"], (outs[0]["advantage"] + outs[1]["advantage"]) / 2)
    mean_prob = (torch.sigmoid(outs[0]["fall_logit"]) + torch.sigmoid(outs[1]["fall_logit"])) / 2
    torch.testing.assert_close(torch.sigmoid(out["fall_logit"]), mean_prob)
    assert not torch.allclose(outs[0]["advantage"], outs[1]["advantage"])  # the members do disagree
    assert chosen.shape == (5,) and card.library_hash == load_model(two_models[0])[1].library_hash


def test_two_copies_of_one_model_decide_as_it_does(tmp_path, two_models):
    copy = tmp_path / "c" / "model.pt"
    copy.parent.mkdir()
    shutil.copy(two_models[0], copy)
    write_ensemble(tmp_path / "same.json", [two_models[0], copy])
    (ensemble, card), model = load_model(tmp_path / "same.json"), load_model(two_models[0])[0]
    batch = _batch(card)
    with torch.no_grad():
        torch.testing.assert_close(ensemble.choose(ensemble.context(batch), 0.0)[0],
                                   model.choose(model.context(batch), 0.0)[0])


def test_a_changed_or_missing_member_is_refused_naming_it(tmp_path, two_models):
    write_ensemble(tmp_path / "ens.json", list(two_models))
    shutil.copy(two_models[1], two_models[0])  # the first member's file is now another model
    with pytest.raises(CheckpointError, match="a/model.pt is not the file the ensemble recorded"):
        load_model(tmp_path / "ens.json")
    two_models[0].unlink()
    with pytest.raises(CheckpointError, match="a/model.pt is missing"):
        load_model(tmp_path / "ens.json")


def test_members_made_for_another_world_are_refused(tmp_path, two_models):
    blob = read_checkpoint(two_models[1])
    blob["card"]["robot"] = "go2"
    torch.save(blob, two_models[1])
    with pytest.raises(CheckpointError, match="trained with robot = go2, the first with anymal"):
        write_ensemble(tmp_path / "ens.json", list(two_models))
    assert not list(tmp_path.glob("ens.json*"))  # nothing written


def test_the_selection_rule_is_stored_in_the_ensemble_file(tmp_path, two_models):
    path = tmp_path / "ens.json"
    write_ensemble(path, list(two_models))
    set_selection(path, {"margin": 0.05, "hold": True, "chosen_on": "validation"})
    ensemble, card = load_model(path)
    assert (ensemble.margin, ensemble.hold) == (0.05, True) and card.selection["chosen_on"] == "validation"
    assert json.loads(path.read_text())["members"][0]["path"] == "a/model.pt"  # relative to the file


def test_the_command_line_writes_one_and_refuses_bad_input(tmp_path, two_models):
    def cli(*args):
        return subprocess.run([sys.executable, "-m", "cart.ensemble", *args], capture_output=True, text=True,
                              cwd=ROOT)
    out = tmp_path / "ens.json"
    run = cli(f"out={out}", f"members={two_models[0]},{two_models[1]}")
    assert run.returncode == 0, run.stderr
    assert json.loads(run.stdout)["members"] == ["a/model.pt", "b/model.pt"]
    before = out.read_text()
    for args, message in [((f"out={out}", f"members={two_models[0]},{two_models[1]}"), "exists"),
                          ((f"out={tmp_path / 'x.json'}", f"members={two_models[0]}"), "two or more"),
                          ((f"out={tmp_path / 'x.pt'}", f"members={two_models[0]},{two_models[1]}"), ".json file"),
                          ((f"out={tmp_path / 'x.json'}",), "members= are both required"),
                          (("size=3",), "size=3: unknown argument")]:
        run = cli(*args)
        assert run.returncode == 2 and len(run.stderr.strip().splitlines()) == 1 and message in run.stderr
    assert out.read_text() == before and not (tmp_path / "x.json").exists()


def test_an_ensemble_drives_closed_loop_validation_courses(tmp_path, monkeypatch, two_models):
    bench = load_benchmark("selection_rule")
    monkeypatch.setattr(sys.modules["evaluation_bench"], "RESULTS", tmp_path)
    ens = tmp_path / "ens.json"
    write_ensemble(ens, list(two_models))
    world = ["robot=anymal", "terrain=snow_grass", *SMALL[:3], "eval.workers=1", "eval.max_decisions=3",
             "eval.terrains=[snow_grass]", "eval.difficulties=[0.3]"]
    line = bench.main([f"ckpt={ens}", "result=rule", "margins=0", "trials=1", f"out={tmp_path / 'trials'}",
                       "store=true", *world])
    assert line["chosen"]["margin"] == 0.0
    assert load_model(ens)[1].selection["by"] == "benchmarks/selection_rule.py"
    rows = (tmp_path / "trials" / "no_hold" / "margin_0" / "trials.jsonl").read_text().splitlines()
    assert len(rows) == 1 and '"method": "cart"' in rows[0]


def test_the_vision_part_of_the_joint_context_is_each_members_ct(tmp_path, two_models):
    write_ensemble(tmp_path / "ens.json", list(two_models))
    ensemble, card = load_model(tmp_path / "ens.json")
    members = [load_model(p)[0] for p in two_models]
    width = members[0].context_dim
    assert members[0].vision_dims and len(members[0].vision_dims) < width  # c_t, then z_p
    assert ensemble.vision_dims == members[0].vision_dims + [width + i for i in members[1].vision_dims]
    batch = _batch(card)
    with torch.no_grad():
        joint = ensemble.context(batch)[:, ensemble.vision_dims]
        own = torch.cat([m.context(batch)[:, m.vision_dims] for m in members], dim=-1)
    torch.testing.assert_close(joint, own)


def test_the_paradox_study_takes_an_ensemble_for_cart(tmp_path, two_models):
    ens = tmp_path / "ens.json"
    write_ensemble(ens, list(two_models))
    course = ["terrain.start_length=0.6", "terrain.tile_length_range=[1.0,1.0]", "terrain.num_tiles=3"]
    run = subprocess.run([sys.executable, "-m", "cart.experiments.snow_grass", *SMALL,
                          f"hydra.run.dir={tmp_path / 'out'}", f"ckpt={ens}", *course,
                          "study.calibration_runs=1", "study.calibration_decisions=8",
                          "study.traversals=1", "study.traversal_decisions=12", "study.compare_trials=1",
                          f"study.results_json={tmp_path / 'paradox.json'}", "study.methods=[nominal,cart]"],
                         cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, run.stderr[-2000:]
    saved = json.loads((tmp_path / "paradox.json").read_text())
    assert set(saved["methods"]) == {"nominal", "cart"} and saved["paired"]["cart_vs_nominal"]["courses"] == 1
    assert set(saved["agreement"]) == {"full", "vision"}  # the vision-only centroids: the members' c_t
