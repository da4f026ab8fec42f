"""A tiny labelled dataset: shapes, labels that discriminate, exact re-rolls, no side effects."""

from __future__ import annotations

import lightning as L
import numpy as np
import pytest
import torch
from conftest import compose
from omegaconf import OmegaConf

from cart.data.collect import Episode, behaviour_chooser, episode_seeds, run_episode
from cart.data.datamodule import CartDataModule
from cart.data.generation import generate
from cart.modules.mesh import MeshEncoder
from cart.modules.probe import LinearProbe
from cart.tss import build_library

TINY = ["terrain=rough", "tss.alphas=[0.6,0.8,1.0,1.2]", "tss.dhs=[-0.04,0.04]", "tss.seq_len=2",
        "data.shard_size=3", "data.num_samples=6", "data.max_decisions=3", "data.workers=1",
        "task.image_height=24", "task.image_width=32"]


@pytest.fixture(scope="module")
def tiny_dataset(tmp_path_factory):
    cfg = compose("generate", *TINY, f"data.root={tmp_path_factory.mktemp('data')}")
    return cfg, generate(cfg, progress=False)


def test_tiny_dataset_shapes_and_dtypes(tiny_dataset):
    cfg, summary = tiny_dataset
    assert summary["samples"] == 6 and len(summary["manifest_sha256"]) == 64
    dm = CartDataModule(summary["dir"], batch_size=8, val_fraction=0.5)
    dm.setup()
    k = build_library(OmegaConf.to_object(cfg.tss)).size
    assert k >= 8
    assert len(dm.train_set) + len(dm.val_set) == 6
    train_eps = {int(dm.train_set[i]["episode"]) for i in range(len(dm.train_set))}
    val_eps = {int(dm.val_set[i]["episode"]) for i in range(len(dm.val_set))}
    assert train_eps and val_eps and not train_eps & val_eps  # split by episode
    sample = dm.train_set[0]
    assert sample["rgbd"].shape == (4, 24, 32) and sample["rgbd"].dtype.is_floating_point
    assert 0.0 <= float(sample["rgbd"][:3].min()) and float(sample["rgbd"][:3].max()) <= 1.0
    assert sample["height_scan"].shape == (128,)
    assert sample["proprio"].shape == (20, 57)
    assert sample["costs"].shape == (k,) and sample["cost_terms"].shape == (k, 3)
    assert sample["fell"].shape == (k,) and str(sample["fell"].dtype) == "torch.bool"
    assert 0 <= int(sample["executed"]) < k
    costs = np.stack([dm.train_set[i]["costs"].numpy() for i in range(len(dm.train_set))])
    assert (costs.std(axis=1) > 1e-3).all()  # candidates are told apart at every decision


def test_rerolling_the_best_candidate_reproduces_its_cost_exactly():
    cfg = compose("generate", *TINY)
    library = build_library(OmegaConf.to_object(cfg.tss))
    ep = Episode(cfg, library, episode_seeds(OmegaConf.to_object(cfg.data), 0, 0))
    ep.act(1.0, 0.0)
    qpos = ep.data.qpos.copy()
    labels = ep.brancher.label(library)
    np.testing.assert_array_equal(ep.data.qpos, qpos)  # the episode's own state is untouched
    best = int(np.argmin(labels.costs))
    again = ep.brancher.rollout(library.sequences[best:best + 1])  # alone, not in the batch of K
    assert again.costs[0] == labels.costs[best]
    np.testing.assert_array_equal(again.terms[0], labels.terms[best])
    assert again.fell[0] == labels.fell[best]
    ep.task.close()


def test_labelling_leaves_the_executed_trajectory_unchanged():
    cfg = compose("generate", *TINY, "data.max_decisions=5")
    library = build_library(OmegaConf.to_object(cfg.tss))
    data = OmegaConf.to_object(cfg.data)
    labelled, q_labelled, *_ = run_episode(cfg, library, episode_seeds(data, 0, 1), 5, behaviour_chooser(0.5))
    executed = iter([s["executed"] for s in labelled])
    replay, q_replay, *_ = run_episode(cfg, library, episode_seeds(data, 0, 1), 5,
                                   lambda labels, rng, k, obs: next(executed), label=False, observe=False)
    assert len(replay) == len(labelled)
    np.testing.assert_array_equal(q_labelled, q_replay)


def test_linear_probe_trains_on_a_frozen_encoder(tiny_dataset):
    _, summary = tiny_dataset
    dm = CartDataModule(summary["dir"], batch_size=4, val_fraction=0.5)
    dm.setup()
    encoder = MeshEncoder()
    frozen = {k: v.clone() for k, v in encoder.state_dict().items()}
    probe = LinearProbe(encoder, num_classes=len(dm.train_set.vocab["physical"]))
    trainer = L.Trainer(max_epochs=3, logger=False, enable_checkpointing=False, enable_progress_bar=False,
                        enable_model_summary=False)
    trainer.fit(probe, datamodule=dm)
    assert 0.0 <= float(trainer.callback_metrics["probe/accuracy"]) <= 1.0
    for k, v in encoder.state_dict().items():  # the encoder itself, BatchNorm statistics included, is untouched
        assert torch.equal(v, frozen[k]), k


def test_robust_labels_average_noisy_copies_deterministically():
    from cart.data.generation import dataset_spec

    cfg = compose("generate", *TINY, "data.max_decisions=2")
    library = build_library(OmegaConf.to_object(cfg.tss))
    data = OmegaConf.to_object(cfg.data)
    exact = run_episode(cfg, library, episode_seeds(data, 0, 0), 2, behaviour_chooser(1.0), observe=False)
    assert "label_copies" not in dataset_spec(cfg, library)["data"]  # exact-label datasets keep their hashes
    cfg.data.label_copies = 3
    robust = run_episode(cfg, library, episode_seeds(data, 0, 0), 2, behaviour_chooser(1.0), observe=False)
    again = run_episode(cfg, library, episode_seeds(data, 0, 0), 2, behaviour_chooser(1.0), observe=False)
    assert dataset_spec(cfg, library)["data"]["label_copies"] == 3
    assert robust.samples[0]["costs"].shape == exact.samples[0]["costs"].shape
    assert not np.allclose(robust.samples[0]["costs"], exact.samples[0]["costs"])  # the copies are perturbed
    # and drawn from the seeds alone
    np.testing.assert_array_equal(robust.samples[0]["costs"], again.samples[0]["costs"])
