# ruff: noqa: I001  (cart must be imported before mujoco)
from __future__ import annotations

import cart  # noqa: F401  (first: selects MUJOCO_GL=egl before mujoco picks a GL backend)

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import mujoco
import pytest
import torch
from hydra import compose as hydra_compose
from hydra import initialize_config_dir
from omegaconf import DictConfig

import cart.config.store  # noqa: F401
from cart.sim.control.base import BaseCommand
from cart.sim.setup import controller_factory, world_from_config
from cart.sim.world import place_robot

ROOT = Path(__file__).resolve().parents[1]


def load_benchmark(stem: str):
    """benchmarks/<stem>.py as a module, with benchmarks/ importable as it is when run as a script."""
    spec = importlib.util.spec_from_file_location(stem, ROOT / "benchmarks" / f"{stem}.py")
    bench = importlib.util.module_from_spec(spec)
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        spec.loader.exec_module(bench)
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))
    return bench
CONF = ROOT / "conf"


def compose(config: str, *overrides: str) -> DictConfig:
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return hydra_compose(config, overrides=list(overrides))


def compose_walk(*overrides: str) -> DictConfig:
    return compose("walk", *overrides)


class Sim:
    """A compiled world with its controller, stepped at the control rate."""

    def __init__(self, *overrides: str) -> None:
        self.cfg = compose_walk(*overrides)
        self.world = world_from_config(self.cfg)
        self.physics, self.layout = self.world.compile()
        self.model, self.data = self.physics.model.ptr, self.physics.data.ptr
        self.controller = controller_factory(self.cfg, self.world.robot)(self.layout)
        h0 = self.world.robot.h0
        place_robot(self.model, self.data, self.layout, self.world.course, self.controller.standing_pose(h0), h0 + 0.01)
        self.controller.reset(self.model, self.data)

    def step(self, command: BaseCommand, ticks: int = 1) -> None:
        for _ in range(ticks):
            self.controller.compute(self.data, command)
            mujoco.mj_step(self.model, self.data, self.cfg.physics.control_substeps)


@pytest.fixture
def sim_factory():
    return Sim


class FirstToken(torch.nn.Module):
    """A fusion that passes its first modality through: model tests on one input (the height scan)."""

    def __init__(self, dim: int) -> None:
        super().__init__()
        self.out_dim = dim

    def forward(self, tokens: list[torch.Tensor]) -> torch.Tensor:
        return tokens[0]


class ScriptedModel(torch.nn.Module):
    """A stand-in for a trained model in CartPolicy tests: the library's sequences, the paper's
    decision rule (no hold, no speed-up delay or cost, no step limit) and a context that ignores
    the observation; a subclass's ``predict`` says what it predicts, and the policy's rule chooses."""

    def __init__(self, sequences: torch.Tensor, nominal_index: int, margin: float = 0.0) -> None:
        super().__init__()
        self.register_buffer("sequences", sequences)
        self.nominal_index, self.margin, self.fall_cost, self.heads = nominal_index, margin, 5.0, True
        self.hold, self.speedup_after, self.speedup_cost, self.max_alpha_step = False, 1, 0.0, None
        self.w = torch.nn.Parameter(torch.zeros(1))

    @property
    def device(self):
        return self.w.device

    def context(self, batch, mask_exteroception=False):
        return torch.zeros(1, 4)


SMALL = ["task.image_height=24", "task.image_width=32", "tss.seq_len=1", "study.workers=1", "eval.workers=1"]


def observation_batch_for(card, n: int = 5) -> dict[str, torch.Tensor]:
    """Random observations of the sizes a model card was trained for (seeded)."""
    g = torch.Generator().manual_seed(0)
    return {"rgbd": torch.rand(n, 4, *card.image_size, generator=g),
            "height_scan": torch.randn(n, card.scan_size, generator=g) * 0.05,
            "proprio": torch.randn(n, *card.proprio_shape, generator=g)}


def last_json(result: subprocess.CompletedProcess) -> dict:
    assert result.returncode == 0, result.stderr[-3000:]
    return json.loads(result.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="session")
def trained_checkpoint(tmp_path_factory) -> Path:
    """A CART model trained (3 epochs on 12 labelled ANYmal snow/grass samples, small images) with
    the fall and gain heads the closed-loop experiments train: the studies and the replay drive a
    model whose weights came from rollout costs, not an initialisation, under the margin rule."""
    tmp = tmp_path_factory.mktemp("trained")
    result = subprocess.run([sys.executable, "train.py", "robot=anymal", "terrain=snow_grass", *SMALL[:3],
                             "data.num_samples=12", "data.shard_size=6", "data.max_decisions=6", "data.workers=1",
                             "data.batch_size=4", "trainer.max_epochs=3", "final_eval=false",
                             "model.loss.fall_weight=1.0", "model.loss.gain_weight=1.0",
                             "callbacks.closed_loop=null", "logger=csv", f"data.root={tmp / 'data'}",
                             f"hydra.run.dir={tmp / 'run'}"], cwd=ROOT, capture_output=True, text=True, timeout=900)
    last_json(result)
    return tmp / "run" / "model.pt"
