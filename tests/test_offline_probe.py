"""Offline metrics on a shared probe, and their correlation with closed loop across variants."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from conftest import ROOT, FirstToken, compose, load_benchmark
from omegaconf import OmegaConf

from cart.data.collect import episode_seeds
from cart.data.generation import PROBE_STREAM
from cart.errors import ConfigError
from cart.eval.correlation import average_ranks, correlation, pearson, spearman
from cart.eval.offline_probe import probe_config, probe_metrics
from cart.modules.cart_module import CARTModule
from cart.modules.mesh import MeshEncoder
from cart.modules.ranking import selection_metrics
from cart.modules.scorer import Scorer
from cart.modules.sequence import SequenceEncoder


def test_rank_correlations_by_hand():
    assert average_ranks(np.array([3.0, 1.0, 2.0, 2.0])).tolist() == [3.0, 0.0, 1.5, 1.5]
    x = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    assert spearman(x, x**3) == pytest.approx(1.0) and pearson(x, x**3) < 0.95  # monotone, not linear
    assert spearman(x, -x) == pytest.approx(-1.0)
    assert np.isnan(pearson(x, np.ones(5)))  # a constant side has no correlation


def test_correlation_interval_and_what_counts():
    rng = np.random.default_rng(0)
    x = np.arange(12, dtype=float)
    y = x + rng.normal(0.0, 2.0, 12)
    c = correlation(np.append(x, np.nan), np.append(y, 1.0), np.random.default_rng(1), n_boot=500)
    assert c["n"] == 12  # the pair with a missing side is left out
    for name in ("spearman", "pearson"):
        lo, hi = c[f"{name}_ci95"]
        assert -1.0 <= lo <= c[name] <= hi <= 1.0 and c[name] > 0.5
    few = correlation(np.array([1.0, 2.0]), np.array([2.0, 1.0]), np.random.default_rng(0))
    assert few["n"] == 2 and np.isnan(few["spearman"])  # fewer than three variants: nothing to say



def _heads_model() -> CARTModule:
    seqs = torch.tensor([[[a, 0.0]] for a in (0.6, 1.0, 1.2, 1.4)])
    with torch.random.fork_rng():
        torch.manual_seed(0)
        return CARTModule(seqs, nominal_index=1, mesh=MeshEncoder(in_dim=8, hidden=32, out_dim=16),
                          fusion=lambda in_dims: FirstToken(in_dims[0]),
                          sequence_encoder=lambda seq_len: SequenceEncoder(seq_len, hidden=16, out_dim=8),
                          scorer=lambda **kw: Scorer(hidden=64, **kw), loss={"fall_weight": 1.0, "gain_weight": 1.0},
                          ext_dropout=0.0).eval()


def _samples(n: int) -> list[dict]:
    gen = torch.Generator().manual_seed(3)
    out = []
    for _ in range(n):
        costs = torch.rand(4, generator=gen)
        fell = torch.rand(4, generator=gen) < 0.3
        out.append({"height_scan": torch.randn(8, generator=gen), "costs": costs + 5.0 * fell, "fell": fell,
                    "physical": torch.tensor(0)})
    return out


def test_probe_metrics_score_the_rule_the_variant_drives_by():
    model, samples = _heads_model(), _samples(50)
    batch = {k: torch.stack([s[k] for s in samples]) for k in samples[0]}
    with torch.no_grad():
        chosen, out = model.choose(model.context(batch), 0.0)
    direct = selection_metrics(out["score"], batch["costs"], 1, batch["fell"], chosen)
    m = probe_metrics(model, samples, margin=0.0, batch_size=16)  # batches of 16: the means are over all 50
    assert m["regret"] == pytest.approx(float(direct["regret"].mean()), rel=1e-5)
    assert m["fall_regret"] == pytest.approx(float(direct["fall_regret"].mean()))
    assert m["falls_vs_nominal"] == pytest.approx(m["choice_falls"] - m["nominal_falls"])
    assert m["deviates"] == pytest.approx(float((chosen != 1).float().mean())) and m["deviates"] > 0
    kept = probe_metrics(model, samples, margin=1e9)  # no predicted gain clears it: always nominal
    assert kept["deviates"] == 0.0 and kept["falls_vs_nominal"] == 0.0
    assert kept["regret_vs_nominal"] == pytest.approx(1.0, abs=1e-6)


def test_probes_label_courses_no_training_data_comes_from(tmp_path):
    cfg = compose("train", "experiment=closed_loop")
    falls = probe_config(cfg, "falls", 64, 0.7, 4, tmp_path)
    episodes = probe_config(cfg, "episodes", 64, 0.7, 4, tmp_path)
    assert falls.data.fall_window == 4 and falls.data.max_decisions == cfg.falls.max_decisions
    assert episodes.data.fall_window == 0 and episodes.data.max_decisions == cfg.data.max_decisions
    assert list(falls.data.difficulty_range) == [0.7, 0.7] and falls.data.root == str(tmp_path)
    assert cfg.data.fall_window == 0 and cfg.data.root != str(tmp_path)  # the run's config is untouched
    data = OmegaConf.to_object(episodes.data)
    probe = {episode_seeds(data, s, e, PROBE_STREAM).terrain for s in range(8) for e in range(20)}
    training = {episode_seeds(data, s, e, stream).terrain for s in range(8) for e in range(20)
                for stream in (0, 1000, 1001, 2000)}
    assert not probe & training
    with pytest.raises(ConfigError, match="probe="):
        probe_config(cfg, "stairs", 64, 0.7, 4, tmp_path)
    with pytest.raises(ConfigError, match="probe.difficulty"):
        probe_config(cfg, "falls", 64, 1.5, 4, tmp_path)
    with pytest.raises(ConfigError, match="probe.samples"):
        probe_config(cfg, "falls", 0, 0.7, 4, tmp_path)


def test_the_benchmark_names_a_bad_argument():
    bench = load_benchmark("offline_vs_closed_loop")
    with pytest.raises(ConfigError, match="probe.size: unknown"):
        bench.parse(["ablation=x", "probe.size=3"])
    with pytest.raises(ConfigError, match="probe.samples='many'"):
        bench.parse(["ablation=x", "probe.samples=many"])
    with pytest.raises(ConfigError, match="ablation"):
        bench.parse(["probe.samples=3"])
    with pytest.raises(ConfigError, match="not a closed-loop ablation result"):
        bench.read_ablation("no_such_result")
    rules = bench.distinct_rules({"a": {"ckpt": "m.pt", "margin": 0.05},
                                  "a_margin5": {"ckpt": "./m.pt", "margin": 0.05},
                                  "a_margin0": {"ckpt": "m.pt", "margin": 0.0}})
    assert list(rules) == ["a", "a_margin0"]  # the stored margin named twice counts once
    gated = bench.distinct_rules({"a": {"ckpt": "m.pt", "margin": 0.0},
                                  "a_gate": {"ckpt": "m.pt", "margin": 0.0, "fall_gate": 0.3}})
    assert list(gated) == ["a", "a_gate"]  # a fall gate makes another rule
    out, stem, probe, overrides = bench.parse(["ablation=abl", "probe.difficulty=0.8"])
    assert stem == "abl" and probe["difficulty"] == 0.8 and overrides == ["experiment=closed_loop"]


def test_an_ablation_variant_names_its_margin_and_fall_gate():
    rule = load_benchmark("closed_loop_ablation").variant_rule
    assert rule("v", "run/model.pt") == ("run/model.pt", [])
    assert rule("v", "run/model.pt@0@gate=0.3") == ("run/model.pt", ["eval.margin=0.0", "eval.fall_gate=0.3"])
    with pytest.raises(ConfigError, match="v=m.pt@fast: 'fast' is neither a margin"):
        rule("v", "m.pt@fast")


def test_an_ablation_takes_config_groups_and_keys_as_overrides_and_other_names_as_variants():
    split = load_benchmark("closed_loop_ablation").split_arguments
    variants, overrides, stem = split(["robot=go2_mjcf", "controller=onnx_policy", "eval.hold=true", "difficulty=0.3",
                                       "hold2=run/model.pt@0.02", "result=go2_hold"])
    assert overrides == ["robot=go2_mjcf", "controller=onnx_policy", "eval.hold=true", "difficulty=0.3"]
    assert variants == [("hold2", "run/model.pt", ["eval.margin=0.02"])] and stem == "go2_hold"


def test_benchmark_arguments_are_split_and_a_result_stem_is_checked_before_any_work():
    helpers = load_benchmark("evaluation_bench")
    assert helpers.split_arg(["a=1", "result=x", "b.c=2", "result=y"], "result", "d") == ("y", ["a=1", "b.c=2"])
    assert helpers.split_arg(["a=1"], "result", "d") == ("d", ["a=1"])
    out, rest = helpers.split_out(["out=/tmp/run", "eval.trials=2"], ROOT / "default")
    assert (str(out), rest) == ("/tmp/run", ["eval.trials=2"])
    with pytest.raises(ConfigError, match=r"result='\.\./x': a file stem"):
        load_benchmark("closed_loop").main(["result=../x", "ckpt=/nonexistent.pt"])
