"""The paper's studies at a tiny scale: each runs end to end and writes numbers; bad input is one line."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, SMALL, compose, last_json, load_benchmark

from cart.data.generation import dataset_spec, spec_hash
from cart.errors import ConfigError
from cart.eval.checkpoints import load_checkpoint
from cart.experiments.common import pearson
from cart.experiments.snow_grass import comparison_seeds, natural_classes
from cart.experiments.sweep_summary import collect
from cart.tss import build_library


def study(name: str, tmp_path, *overrides: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", f"cart.experiments.{name}", *SMALL,
                           f"hydra.run.dir={tmp_path / 'out'}", *overrides],
                          cwd=ROOT, capture_output=True, text=True, timeout=900)


def rows(path) -> list[dict]:
    with open(path) as f:
        return list(csv.DictReader(f))


def test_dq_vibration_writes_runs_plot_and_correlation(tmp_path):
    out = last_json(study("dq_vibration", tmp_path, "study.speeds=[0.4]", "study.offsets=[0.0,0.02,0.04]",
                          "study.seeds=1", "study.duration=2.0"))
    runs = rows(tmp_path / "out" / "runs.csv")
    assert [float(r["dq"]) for r in runs] == [0.0, 0.02, 0.04] and all(float(r["angular_rate_var"]) > 0 for r in runs)
    # the reported r is Pearson's over the runs it wrote (three points: not +-1 by construction)
    assert out["r_dq_vibration"] == pytest.approx(pearson([float(r["dq"]) for r in runs],
                                                          [float(r["angular_rate_var"]) for r in runs]))
    assert json.loads((tmp_path / "out" / "result.json").read_text()) == out
    assert (tmp_path / "out" / "vibration_vs_dq.png").stat().st_size > 0
    assert f"{out['r_dq_vibration']:.3f}" in (tmp_path / "out" / "summary.md").read_text()


def test_success_vs_difficulty_tables_every_terrain_and_level(tmp_path):
    out = last_json(study("success_vs_difficulty", tmp_path, "eval.terrains=[rough,slope_up]",
                          "eval.difficulties=[0.2,0.8]", "eval.methods=[nominal,conservative]", "eval.trials=2",
                          "eval.max_decisions=2"))
    assert set(out["success_rate"]) == {"nominal", "conservative"}
    table = rows(tmp_path / "out" / "success_by_difficulty.csv")
    trials = rows(tmp_path / "out" / "results.csv")
    assert len(table) == 2 * 2 * 2
    for t in table:  # each cell is the mean success of that scenario's trials
        mine = [float(r["success"] == "True") for r in trials if r["terrain"] == t["terrain"]
                and float(r["difficulty"]) == float(t["difficulty"]) and r["method"] == t["method"]]
        assert len(mine) == 2 and float(t["success_rate"]) == pytest.approx(sum(mine) / 2)
    assert "### slope_up" in (tmp_path / "out" / "summary.md").read_text()
    assert (tmp_path / "out" / "success_vs_difficulty.png").stat().st_size > 0


def test_blind_phase_compares_runs_and_embeddings(tmp_path, trained_checkpoint):
    out = last_json(study("blind_phase", tmp_path, f"ckpt={trained_checkpoint}", "robot=anymal",
                          "study.sequences=2", "study.normal_decisions=2", "study.blind_decisions=2",
                          "study.max_decisions=8", "study.perplexity=3"))
    runs = rows(tmp_path / "out" / "runs.csv")
    assert len(runs) == 4 and out["runs"] == 2
    by = {(int(r["sequence"]), r["method"]): float(r["angular_rate_var"]) for r in runs}
    assert out["vibration_reduced"] == sum(by[(i, "baseline+cart")] < by[(i, "baseline")] for i in range(2))
    assert out["both_finished"] == 0 and out["time_ratio"] is None  # 3 s runs: nobody reaches the goal
    assert set(out["shift_ratio"]) == {"cart", "baseline"} and all(v > 0 for v in out["shift_ratio"].values())
    for name in ("velocity_profile.png", "blind_metrics.png", "context_tsne.png", "summary.md"):
        assert (tmp_path / "out" / name).stat().st_size > 0


def test_snow_grass_assigns_contexts_along_the_paradox_course(tmp_path, monkeypatch, trained_checkpoint):
    course = ["terrain.start_length=0.6", "terrain.tile_length_range=[1.0,1.0]", "terrain.num_tiles=3"]
    command = [f"ckpt={trained_checkpoint}", *course, "study.calibration_runs=1",
               "study.calibration_decisions=8", "study.traversals=1", "study.traversal_decisions=16",
               "study.compare_trials=1", "study.compare_courses=[4002003]",  # one chosen course
               f"study.results_json={tmp_path / 'paradox.json'}", "eval.hold=true", "eval.margin=10.0",
               "eval.conservative_alpha=0.8", "study.methods=[nominal,cart,oracle,look_only,conservative]",
               "eval.look_commands={snow:[0.6,0.0],grass:[1.2,0.0]}"]
    out = last_json(study("snow_grass", tmp_path, *command))
    saved = json.loads((tmp_path / "paradox.json").read_text())
    # the eval's selection rule reaches the study's CART: a margin no predicted gain can clear, held
    # from the nominal command, keeps it on (1.0, 0.0) in the traversals and the comparison alike
    assert saved["selection_rule"] == {"margin": 10.0, "hold": True, "fall_gate": None, "fall_cost": None,
                                       "speedup_after": None, "speedup_cost": None, "max_alpha_step": None}
    own_price = load_checkpoint(trained_checkpoint).fall_cost  # unset: the model's own
    assert saved["applied_rules"] == {"cart": {"margin": 10.0, "hold": True, "fall_gate": None,  # no vision_only
                                               "fall_cost": own_price, "speedup_after": 1,
                                               "speedup_cost": 0.0, "max_alpha_step": None}}
    assert saved["command"].startswith("python -m cart.experiments.snow_grass ") and "study.compare_trials=1" in saved[
        "command"]
    assert set(saved["methods"]) == {"nominal", "cart", "oracle", "look_only", "conservative"}
    assert saved["look_commands"] == {"snow": [0.6, 0.0], "grass": [1.2, 0.0]} and saved["conservative_alpha"] == 0.8
    for metrics in saved["methods"].values():
        assert {"time", "slip", "slip_per_m", "fell", "angular_rate_var"} <= set(metrics)
    assert saved["paired"]["cart_vs_nominal"]["courses"] == 1  # the same held-out course, paired by seed
    assert saved["paired"]["cart_vs_look_only"]["courses"] == 1
    assert set(saved["fall_hazard"]) == set(saved["methods"])  # per method, per feel, per change of command
    assert all(v["decisions"] >= v["falls"] >= 0 for feel in saved["fall_hazard"]["cart"].values()
               for v in feel.values())
    pairs = saved["paired"]["cart_vs_nominal"]["fall_pairs"]  # falls course by course, as the JSON records them
    assert pairs["both"] + pairs["only_a"] == saved["paired"]["cart_vs_nominal"]["falls"][0]
    assert pairs["both"] + pairs["only_b"] == saved["paired"]["cart_vs_nominal"]["falls"][1]
    # each fall lies on one visit of one feel: on a visit both made, or on one only the faller reached
    tiles = saved["paired"]["cart_vs_nominal"]["tile_falls"].values()
    for side, only in ((0, "only_a"), (1, "only_b")):
        assert sum(t["both"] + t[only] + t["unpaired_falls"][side] for t in tiles) == pairs["both"] + pairs[only]
    trials = (tmp_path / "out" / "trials.csv").read_text().splitlines()
    assert trials[0].startswith("method,seed,") and len(trials) == 1 + 5  # one row per method's trial
    assert {line.split(",")[1] for line in trials[1:]} == {"4002003"}  # the chosen course, not the first
    assert saved["oracle_commands"] and all("/" in k and len(v) == 2 for k, v in saved["oracle_commands"].items())
    assert set(saved["oracle_best_commands"]) == set(saved["oracle_commands"])  # expected-cost bests, same surfaces
    assert all(len(v["costs"]) == 12 for v in saved["oracle_expected_cost_table"].values())  # every constant command
    assert isinstance(saved["best_command_contrasts"], list)
    # null when the model commands the same on both true classes (nothing to follow)
    assert saved["switch_fraction"] is None or 0.0 <= saved["switch_fraction"] <= 1.0
    assert saved["held_visits"] >= 0 and (saved["feel_share"] is None or 0.0 <= saved["feel_share"] <= 1.0)
    profiles = rows(tmp_path / "out" / "profiles.csv")
    assert {r["method"] for r in profiles} == {"nominal", "cart", "oracle", "look_only", "conservative"}
    assert {float(r["alpha"]) for r in profiles if r["method"] == "conservative"} == {0.8}  # eval's, not 0.6
    assert {"seed", "decision", "surface", "alpha", "dh", "speed"} <= set(profiles[0])
    assert all(float(r["speed"]) > -1.0 for r in profiles)  # every compared trial's decisions carry one
    # look_only commands its table's entry for the look under the base, whatever the feel; nominal elsewhere
    table = {"snow": 0.6, "grass": 1.2}
    looked = [(r["surface"].split("/")[0], float(r["alpha"])) for r in profiles if r["method"] == "look_only"]
    assert all(alpha == table.get(look, 1.0) for look, alpha in looked)
    assert {look for look, _ in looked} & set(table)  # the course reached a listed look
    assert {(float(r["alpha"]), float(r["dh"])) for r in profiles if r["method"] == "cart"} == {(1.0, 0.0)}
    assert saved["paradox_visits"] >= 1 and set(saved["natural_commands"]) <= {"snow", "grass", "concrete"}
    assert (tmp_path / "out" / "command_profiles.png").stat().st_size > 0
    # the comparison's trials are kept as they finish: a rerun into the same directory drives only
    # the missing ones (cart's, dropped here, comes back the same) and reads the others as stored
    record = tmp_path / "out" / "comparison" / "trials.jsonl"
    entries = [json.loads(line) for line in record.read_text().splitlines()]
    assert sorted(e["row"]["method"] for e in entries) == sorted(saved["methods"])
    first_cart = next(e["row"] for e in entries if e["row"]["method"] == "cart")
    kept = [e for e in entries if e["row"]["method"] != "cart"]
    next(e for e in kept if e["row"]["method"] == "nominal")["row"]["time"] = 999.0  # a value no trial gives
    record.write_text("".join(json.dumps(e) + "\n" for e in kept))
    # so are the calibration runs and traversals: the traversal, dropped, drives again the same
    context = tmp_path / "out" / "context_runs" / "trials.jsonl"
    runs = [json.loads(line) for line in context.read_text().splitlines()]
    driven = sorted(e["row"]["terrain"] for e in runs)  # one calibration run per natural class, one traversal
    assert driven == sorted([*natural_classes(compose("studies/snow_grass")), "paradox"])
    first_traversal = next(e["row"] for e in runs if e["row"]["terrain"] == "paradox")
    # and the calibration runs are read back, not driven again: each class's stored contexts set to
    # the other class's centroid swap the two centroids, so every traversal decision's nearest flips
    calibration = [e["row"] for e in runs if e["row"]["terrain"] != "paradox"]
    centroid = {r["terrain"]: np.mean([c for c, feel in zip(r["context"], r["physical"], strict=True)
                                       if feel == r["terrain"]], axis=0).tolist() for r in calibration}
    for r in calibration:
        r["context"] = [next(v for c, v in centroid.items() if c != r["terrain"])] * len(r["context"])
    context.write_text("".join(json.dumps(e) + "\n" for e in runs if e["row"]["terrain"] != "paradox"))
    assigned = rows(tmp_path / "out" / "decisions.csv")
    again = last_json(study("snow_grass", tmp_path, *command))
    runs = [json.loads(line) for line in context.read_text().splitlines()]
    assert len(runs) == 3 and next(e["row"] for e in runs if e["row"]["terrain"] == "paradox") == first_traversal
    flipped = rows(tmp_path / "out" / "decisions.csv")
    assert [r["physical"] for r in flipped] == [r["physical"] for r in assigned]  # the same traversal
    for part in ("full", "vision"):
        assert all({a[f"assign_{part}"], b[f"assign_{part}"]} == set(centroid)
                   for a, b in zip(assigned, flipped, strict=True))
    entries = [json.loads(line) for line in record.read_text().splitlines()]
    assert len(entries) == 5 and again["methods"]["nominal"]["time"] == 999.0
    assert next(e["row"] for e in entries if e["row"]["method"] == "cart") == first_cart
    assert again["methods"]["cart"] == saved["methods"]["cart"]
    other = study("snow_grass", tmp_path, *command, "difficulty=0.2")  # another comparison: refused, untouched
    assert other.returncode != 0 and "another config" in other.stderr and "Traceback" not in other.stderr
    assert len(record.read_text().splitlines()) == 5 and len(context.read_text().splitlines()) == 3
    for bad, key in ((["terrain=rough"], "terrain=rough"), (["study.methods=[cart,vision_only]"], "vision_only_ckpt"),
                     (["study.methods=[teleport]"], "study.methods"),
                     (["study.methods=[cart,look_only]"], "eval.look_commands")):
        refused = study("snow_grass", tmp_path / "bad", f"ckpt={trained_checkpoint}", *bad)
        assert refused.returncode != 0 and key in refused.stderr and "Traceback" not in refused.stderr
        assert len(refused.stderr.strip().splitlines()) == 1
    decisions = rows(tmp_path / "out" / "decisions.csv")
    assert {"snow", "grass", "paradox"} <= {r["tile"] for r in decisions}
    assert {r["assign_vision"] for r in decisions} <= {"snow", "grass"}
    assert {(float(r["alpha"]), float(r["dh"])) for r in decisions} == {(1.0, 0.0)}
    judged = [r for r in decisions if r["tile"] != "other"]
    for part in ("full", "vision"):  # agreement = nearest centroid is the true physical class
        assert again["agreement"][part] == pytest.approx(
            sum(r[f"assign_{part}"] == r["physical"] for r in judged) / len(judged))
    visits = sum(1 for i, r in enumerate(decisions) if r["tile"] == "paradox"
                 and (i == 0 or decisions[i - 1]["tile"] != "paradox"))
    assert out["paradox_visits"] == visits >= 1
    assert (tmp_path / "out" / "assignment.png").stat().st_size > 0
    pooled_over_replicates(tmp_path, monkeypatch, saved)


def falls_of_studies(tmp_path, first, without_profiles) -> None:
    """benchmarks/paradox_falls.py on the study and a copy of it: every fall of trials.csv placed, each one
    run in both (the copy replays it), no traces without recordings; a study without profiles refused."""
    bench = load_benchmark("paradox_falls")
    copy = tmp_path / "copy"
    copy.mkdir()
    for name in ("result.json", "trials.csv", "profiles.csv"):
        (copy / name).write_text((first / name).read_text())
    out = bench.main([f"studies={first},{copy}", "before=3"])
    fell = {m: sum(r["fell"] == "True" for r in rows(first / "trials.csv") if r["method"] == m)
            for m in out["studies"][0]["trials"]}
    assert {m: len(f) for m, f in out["studies"][0]["falls"].items()} == fell
    assert {m: sum(c.values()) for m, c in out["studies"][0]["falls_by_surface"].items()} == fell
    trials = out["studies"][0]["trials"]
    assert out["shared_falls"] == [{"studies": [0, 1], "same_runs": trials, "same_run_falls": fell,
                                    "shared_prefix": {m: 1.0 for m in trials}}]
    assert out["studies"][0]["traces"] == [] and "before=3" in out["command"]
    assert (tmp_path / "paradox_falls.json").is_file()
    with pytest.raises(ConfigError, match="profiles.csv"):
        bench.main([f"studies={without_profiles}"])
    with pytest.raises(ConfigError, match="before=0"):
        bench.main([f"studies={first}", "before=0"])


def shared_baselines(bench, tmp_path, first, second, saved: dict) -> None:
    """``shared=``: a study of the seed-independent commands alone joins two replicates that lack them,
    one run for both; a learned method or a method a replicate holds too is refused there."""
    third, looks = tmp_path / "replicate3", tmp_path / "looks"
    for path, keep in ((third, ("method,", "cart,")), (looks, ("method,", "nominal,", "look_only,"))):
        path.mkdir()
        (path / "result.json").write_text((first / "result.json").read_text())
        (path / "trials.csv").write_text("\n".join(x for x in (first / "trials.csv").read_text().splitlines()
                                                   if x.startswith(keep)))
    out = bench.main([f"studies={second},{third}", f"shared={looks}", "baselines=nominal,look_only",
                      f"figure={tmp_path / 'replicates.png'}"])
    assert out["shared_baselines"] == ["nominal", "look_only"] and out["shared_studies"] == [str(looks)]
    assert f"shared={looks}" in out["command"]
    for b in ("nominal", "look_only"):
        assert out["pooled"][f"cart_vs_{b}"]["falls"] == [2 * f for f in saved["paired"][f"cart_vs_{b}"]["falls"]]
        # two copies of one replicate against one shared run: the course test counts each course once
        one, courses = saved["paired"][f"cart_vs_{b}"]["fall_pairs"], out["pooled"][f"cart_vs_{b}"]["fall_courses"]
        assert (courses["fewer"], courses["more"], courses["sign_p"]) == (one["only_b"], one["only_a"], one["sign_p"])
    for bad, key in ((first, "holds cart, a learned method"), (second, "holds cart")):
        with pytest.raises(ConfigError, match=f"shared: .*{key}"):
            bench.main([f"studies={second},{third}", f"shared={bad}"])
    with pytest.raises(ConfigError, match="shared: .* holds nominal, which a study in studies="):
        bench.main([f"studies={first},{third}", f"shared={looks}"])
    alone = bench.main([f"studies={third}", f"shared={looks}", "baselines=look_only", f"figure={tmp_path / 'one.png'}"])
    assert alone["replicates"] == 1 and alone["pooled"]["cart_vs_look_only"]["falls"] == \
        saved["paired"]["cart_vs_look_only"]["falls"]
    assert alone["shared_baselines"] == ["look_only"]  # driven apart, though one study holds it now
    with pytest.raises(ConfigError, match="one with shared="):
        bench.main([f"studies={third}"])


def pooled_over_replicates(tmp_path, monkeypatch, saved: dict) -> None:
    """benchmarks/paradox_replicates.py on the study's directory and a second replicate of it whose
    nominal, look_only and constant rows are gone: the first two are then the first study's, shared by both."""
    bench = load_benchmark("paradox_replicates")
    monkeypatch.setattr(sys.modules["evaluation_bench"], "RESULTS", tmp_path)
    first, second = tmp_path / "out", tmp_path / "replicate"
    second.mkdir()
    (second / "result.json").write_text((first / "result.json").read_text())
    lines = (first / "trials.csv").read_text().splitlines()
    dropped = ("nominal,", "look_only,", "conservative,")
    (second / "trials.csv").write_text("\n".join(x for x in lines if not x.startswith(dropped)))
    out = bench.main([f"studies={first},{second}", "baselines=nominal,look_only,vision_only",
                      f"figure={tmp_path / 'replicates.png'}"])
    assert (tmp_path / "replicates.png").stat().st_size > 0
    assert out["shared_baselines"] == ["nominal", "look_only"] and out["replicates"] == 2 and out["courses"] == 1
    pooled = out["pooled"]["cart_vs_nominal"]
    assert (pooled["replicates"], pooled["courses"]) == (2, 2)
    assert pooled["falls"] == [2 * f for f in saved["paired"]["cart_vs_nominal"]["falls"]]
    assert pooled["slip_ratio"] == pytest.approx(saved["paired"]["cart_vs_nominal"]["slip_ratio"])
    # the first study's profiles.csv pairs its falls tile by tile; the second has none, so only its
    # course-level pairs count and the tile pairs are the first study's alone
    first_tiles = out["per_replicate"][0]["paired"]["cart_vs_nominal"]["tile_falls"]
    assert first_tiles == saved["paired"]["cart_vs_nominal"]["tile_falls"]
    assert "tile_falls" not in pooled and "tile_falls" not in out["per_replicate"][1]["paired"]["cart_vs_nominal"]
    assert json.loads((tmp_path / "paradox_replicates.json").read_text())["pooled"].keys() == out["pooled"].keys()
    falls_of_studies(tmp_path, first, second)
    shared_baselines(bench, tmp_path, first, second, saved)
    # the study's constant 0.8 with nominal's 1.0 draws the constant-command line
    lined = bench.main([f"studies={first},{second}", "baselines=nominal,look_only", f"constants={first}",
                        f"figure={tmp_path / 'replicates.png'}"])["falls_above_line"]
    assert set(lined["points"]) == {"0.8", "1"} and lined["courses"] == 1
    assert lined["methods"]["nominal"]["value"] == pytest.approx(0.0)  # a vertex of its own line
    assert len(lined["methods"]["cart"]["per_replicate"]) == 2 and len(lined["methods"]["look_only"]["time"]) == 1
    assert set(lined["contrasts"]) == {"cart_minus_nominal", "cart_minus_look_only"}
    with pytest.raises(ConfigError, match="constants: .* not a constant-command study"):
        bench.main([f"studies={first},{second}", f"constants={second}"])
    refusals = {"method=vision_only": "method=vision_only", "baselines=vision_only": "baselines=vision_only",
                f"studies={first}": "studies="}
    for arg, key in refusals.items():
        with pytest.raises(ConfigError, match=key):
            bench.main([f"studies={first},{second}", arg] if arg.startswith(("method", "baselines")) else [arg])
    (second / "result.json").write_text(json.dumps({**saved, "terrain": "grass_ice"}))
    with pytest.raises(ConfigError, match="different courses"):
        bench.main([f"studies={first},{second}"])
    (second / "trials.csv").write_text("method,seed,success\ncart,one,True\n")
    with pytest.raises(ConfigError, match="trials.csv line 2"):
        bench.main([f"studies={first},{second}"])


def test_labels_along_a_run_sit_beside_the_prediction_and_leave_the_run_as_it_is(trained_checkpoint, tmp_path,
                                                                                   monkeypatch):
    from dataclasses import replace

    from omegaconf import OmegaConf

    from cart.eval.checkpoints import load_checkpoint
    from cart.eval.closed_loop import run_trial
    from cart.eval.eval_config import course_seeds
    from cart.eval.policies import CartPolicy
    from cart.tss import build_library

    bench = load_benchmark("labels_along_run")
    cfg = compose("studies/snow_grass", *SMALL, f"ckpt={trained_checkpoint}", "terrain.start_length=0.6")
    tss = OmegaConf.to_object(cfg.tss)
    library = build_library(tss)
    model = load_checkpoint(cfg.ckpt, cfg)
    plain = run_trial(cfg, library, CartPolicy(model, "cart"), course_seeds(7, cfg.difficulty), 4)
    labelled = bench.LabelledCart(CartPolicy(model, "cart"), library)
    row = run_trial(cfg, library, labelled, course_seeds(7, cfg.difficulty), 4)
    # the labeller branches from a copy of the state: the run is the one CART drives without it
    assert row["alpha_profile"] == plain["alpha_profile"] and row["distance"] == plain["distance"]
    assert len(labelled.rows) == 4 and labelled.predicted_as == labelled.constants  # its own library
    nominal = labelled.constants.index(model.nominal_index)
    rows = bench.with_surfaces(labelled.rows, row)
    for r in rows:
        assert r["label"][nominal] == 0.0 and len(r["predicted"]) == len(r["tracking"]) == len(labelled.commands)
        assert len(r["label_fell"]) == len(r["predicted_fall"]) == len(labelled.commands)
        assert min(r["tracking"]) >= 0.0 and "/" in r["surface"]
    summary = bench.surface_summary(rows, labelled.commands)
    assert sum(e["decisions"] for e in summary.values()) == 4
    for surface, e in summary.items():
        assert sum(e["label_best"].values()) == pytest.approx(1.0) and 0.0 <= e["agreement"] <= 1.0
        assert len(e["tracking"]) == len(e["mean_label"]) == len(e["mean_predicted"]) == len(labelled.commands)
        assert list(e["mean_label"].values())[nominal] == 0.0  # each label is against the nominal's
        assert all(0.0 <= v <= 1.0 for v in [*e["label_fall_rate"].values(), *e["mean_predicted_fall"].values()])
        assert e["commanded_alpha"] == pytest.approx(np.mean([r["alpha"] for r in rows if r["surface"] == surface]))
    # labels over a longer look-ahead: the same commands held for 3 decisions, beside the same prediction
    longer = bench.LabelledCart(CartPolicy(model, "cart"), build_library(replace(tss, seq_len=3)))
    assert run_trial(cfg, library, longer, course_seeds(7, cfg.difficulty), 2)["alpha_profile"] == \
        plain["alpha_profile"][:2]
    assert longer.commands == labelled.commands and longer.rows[0]["predicted"] == labelled.rows[0]["predicted"]
    assert longer.rows[0]["label"] != labelled.rows[0]["label"]
    # two courses: a run each, the summary pooled over their decisions, each tagged with its course
    monkeypatch.setattr(sys.modules["evaluation_bench"], "RESULTS", tmp_path)
    out = bench.main([f"ckpt={trained_checkpoint}", *SMALL, "terrain.start_length=0.6", "seed=7,8", "decisions=2",
                      "result=along"])
    assert [r["seed"] for r in out["runs"]] == [7, 8] and all(r["decisions"] == 2 for r in out["runs"])
    stored = json.loads((tmp_path / "along.json").read_text())
    assert [d["seed"] for d in stored["decisions"]] == [7, 7, 8, 8] and stored["seeds"] == [7, 8]
    assert [d["alpha"] for d in stored["decisions"][:2]] == pytest.approx(plain["alpha_profile"][:2])  # course 7 again
    assert sum(e["decisions"] for e in out["surfaces"].values()) == 4
    with pytest.raises(ConfigError, match="seed: one or more, comma-separated"):
        bench.main([f"ckpt={trained_checkpoint}", "seed=7,x"])


def test_the_paradox_study_drives_the_first_courses_or_the_chosen_ones():
    study_cfg = compose("studies/snow_grass").study
    study_cfg.compare_trials = 3
    assert comparison_seeds(study_cfg) == [4002000, 4002001, 4002002]
    study_cfg.compare_courses = [4002005, 4002000]  # as trials.csv names them, in the order given
    assert comparison_seeds(study_cfg) == [4002005, 4002000]
    study_cfg.compare_courses = 4002007
    assert comparison_seeds(study_cfg) == [4002007]
    for bad, why in (([4001999], ">= 4002000"), ([4002001, 4002001], "each once"), (["a"], "list of course seeds"),
                     ([], "list of course seeds")):
        study_cfg.compare_courses = bad
        with pytest.raises(ConfigError, match=f"study.compare_courses: .*{why}"):
            comparison_seeds(study_cfg)


def test_unknown_study_missing_checkpoint_and_empty_sweep_are_clear_errors(tmp_path):
    bad = subprocess.run([sys.executable, "-m", "cart.experiments", "teleport"], cwd=ROOT, capture_output=True,
                         text=True, timeout=120)
    assert bad.returncode == 2 and "allowed: dq_vibration" in bad.stderr
    scale = study("dq_vibration", tmp_path, "experiment=papr")
    assert scale.returncode == 2 and "papr" in scale.stderr and "paper" in scale.stderr
    assert len(scale.stderr.strip().splitlines()) == 1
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
    cfg = compose("studies/success_vs_difficulty", "experiment=paper")
    assert cfg.study.name == "success_vs_difficulty" and cfg.eval.trials == 100
    assert list(cfg.eval.terrains) == ["boxes", "rough", "slope_up", "slope_down"]


def test_the_go2_paradox_experiment_sets_the_world_of_training_and_of_the_study():
    """The study must drive the world the model was trained in: the experiment's robot, controller
    and velocity-only library reach the study's config (the study itself names no robot)."""
    train = compose("train", "experiment=go2_paradox")
    study = compose("studies/snow_grass", "experiment=go2_paradox", "terrain=grass_rubble")
    for cfg in (train, study):
        assert (cfg.robot.name, list(cfg.tss.dhs), cfg.task.speed) == ("go2_mjcf", [0.0], 0.5)
        assert cfg.controller._target_.endswith("OnnxPolicyController")
    assert (train.terrain.name, study.terrain.name) == ("paradox_train", "grass_rubble")
    assert compose("studies/snow_grass").robot.name == "anymal"


def test_the_long_horizon_powder_experiment_trains_and_studies_one_library():
    """experiment=go2_powder_long: the matched two-feel ground and 4-decision sequences, in the
    training config and in the study's, so its model loads there; a go2_powder model does not."""
    train = compose("train", "experiment=go2_powder_long")
    study = compose("studies/snow_grass", "experiment=go2_powder_long", "terrain=grass_powder")
    assert (train.terrain.name, train.terrain.paradox_rate) == ("paradox_train_grass_powder", 0.4)
    assert {(s.visual, s.physical) for s in train.terrain.surfaces} == {("grass", "grass"), ("powder", "powder")}
    assert train.tss.seq_len == study.tss.seq_len == 4 and train.robot.name == "go2_mjcf"
    long_hash = build_library(train.tss).content_hash
    assert build_library(study.tss).content_hash == long_hash
    assert build_library(compose("train", "experiment=go2_powder").tss).content_hash != long_hash


def test_the_drift_experiment_reaches_down_to_its_one_safe_command():
    """experiment=go2_drift: go2_powder_long's recipe on snowdrifts (powder's friction, softer, a
    look of their own), with 0.4 in the library; its study composes the same library."""
    train = compose("train", "experiment=go2_drift")
    study = compose("studies/snow_grass", "experiment=go2_drift", "terrain=grass_drift")
    assert (train.terrain.name, train.terrain.paradox_rate) == ("paradox_train_grass_drift", 0.4)
    assert {(s.visual, s.physical) for s in train.terrain.surfaces} == {("grass", "grass"),
                                                                       ("drift", "drift")}
    drift, powder = train.surfaces.physical.drift, train.surfaces.physical.powder
    assert drift.solref[0] > powder.solref[0] and drift.friction == powder.friction  # softer, as slippery
    assert train.surfaces.visual.drift.rgb != train.surfaces.visual.powder.rgb
    assert natural_classes(study) == ("grass", "drift")  # the study's two true surfaces
    assert list(train.tss.alphas) == [0.4, 0.6, 0.8, 1.0] and train.tss.seq_len == 4
    assert list(train.eval.terrains) == ["grass_drift"] and train.eval.max_decisions == 200
    assert build_library(study.tss).content_hash == build_library(train.tss).content_hash


def test_the_drift_variants_add_brake_plans_then_longer_episodes_then_a_greedier_behaviour():
    """go2_drift_brake, go2_drift_long_episodes, go2_drift_best_behaviour: each go2_drift plus one
    change to the library or the data, each a dataset of its own; their studies load their models."""
    base = compose("train", "experiment=go2_drift")
    brake, episodes, greedy = (compose("train", f"experiment=go2_drift_{name}")
                               for name in ("brake", "long_episodes", "best_behaviour"))
    patterns = [build_library(c.tss).patterns for c in (base, brake, episodes, greedy)]
    assert "brake" not in patterns[0] and all(p.count("brake") == 3 for p in patterns[1:])  # from 0.6, 0.8, 1.0
    assert (brake.data.max_decisions, episodes.data.max_decisions) == (base.data.max_decisions, 64)
    assert episodes.data.shard_size == 2 * episodes.data.max_decisions  # a shard holds two whole episodes
    assert (episodes.data.p_best, greedy.data.p_best) == (base.data.p_best, 0.9)
    assert len({spec_hash(dataset_spec(c, build_library(c.tss))) for c in (base, brake, episodes, greedy)}) == 4
    study = compose("studies/snow_grass", "experiment=go2_drift_best_behaviour", "terrain=drift_grass")
    assert build_library(study.tss).content_hash == build_library(greedy.tss).content_hash


def test_dispatcher_names_the_run_directory_after_the_study(tmp_path):
    result = subprocess.run([sys.executable, "-m", "cart.experiments", "dq_vibration", "study.speeds=[0.4]",
                             "study.offsets=[0.0]", "study.seeds=1", "study.duration=0.5", "study.workers=1"],
                            cwd=tmp_path, capture_output=True, text=True, timeout=300)
    out = last_json(result)
    assert (tmp_path / "outputs" / "experiments" / "dq_vibration") in Path(out["dir"]).parents
    assert (Path(out["dir"]) / "runs.csv").exists()


def test_go2_drift_track3_is_long_episodes_with_tracking_weighted_three_times():
    """The one change is cost.w_track; the cost weights steer the data episodes and price the labels,
    so the dataset is a new one while the library (and so a loaded model's check) is the same."""
    episodes, track3 = (compose("train", f"experiment=go2_drift_{name}") for name in ("long_episodes", "track3"))
    assert (episodes.cost.w_track, track3.cost.w_track) == (1.0, 3.0)
    assert {k: v for k, v in track3.cost.items() if k != "w_track"} == \
        {k: v for k, v in episodes.cost.items() if k != "w_track"}
    assert track3.data == episodes.data and track3.terrain == episodes.terrain
    specs = [spec_hash(dataset_spec(c, build_library(c.tss))) for c in (episodes, track3)]
    assert specs[0] != specs[1]
    assert build_library(track3.tss).content_hash == build_library(episodes.tss).content_hash
