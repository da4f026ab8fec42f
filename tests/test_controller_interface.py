"""The low-level controller interface: what the task, the labeller and the evaluation call is
on the protocol; a library is checked against the controller's command channels; labels and
closed-loop trials measure a decision's cost with one function."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import compose
from omegaconf import OmegaConf

from cart.data.collect import Episode
from cart.errors import ConfigError
from cart.eval.closed_loop import run_trial
from cart.eval.eval_config import course_seeds
from cart.eval.policies import FixedCommand
from cart.sim.control.base import LowLevelController, check_library_channels
from cart.sim.setup import check_controller_accepts
from cart.tss import build_library

SMALL = ["task.image_height=24", "task.image_width=32", "tss.seq_len=1", "terrain=rough", "difficulty=0.3"]


def test_the_trot_implements_the_protocol(sim_factory):
    sim = sim_factory("robot=anymal", "terrain=flat")
    assert isinstance(sim.controller, LowLevelController)
    assert sim.controller.channels == ("vx", "vy", "yaw_rate", "body_height")
    state = sim.controller.get_state().repeat(3)
    assert state.tick.shape == (3,)


def test_a_library_must_command_only_the_controllers_channels():
    lib = np.array([[[1.0, 0.0]], [[0.8, 0.04]]])
    check_library_channels(lib, ("vx", "vy", "yaw_rate", "body_height"), "trot")
    with pytest.raises(ConfigError, match="tss.dhs.*body height.*policy"):
        check_library_channels(lib, ("vx", "vy", "yaw_rate"), "policy")
    check_library_channels(np.array([[[0.8, 0.0]], [[1.0, 0.0]]]), ("vx", "vy", "yaw_rate"), "policy")
    with pytest.raises(ConfigError, match="tss.alphas"):
        check_library_channels(lib[:, :, :] * [1, 0], ("body_height",), "stand")


def test_a_controller_must_declare_its_channels():
    cfg = compose("generate")
    check_controller_accepts(cfg)
    bad = compose("generate")
    OmegaConf.update(bad, "controller._target_", "cart.sim.control.base.BaseCommand", force_add=True)
    with pytest.raises(ConfigError, match="controller._target_.*channels"):
        check_controller_accepts(bad)


@pytest.mark.parametrize("command", [(1.0, 0.0), (0.6, 0.04)])  # 0.6 and 0.04 have no exact float32
def test_a_trials_decision_costs_what_its_label_says(command):
    """A candidate's label from a state and the realised cost of executing its command from that
    state are one measurement: same physics, same controller, same cost function, same command
    (the library's float32 value applied as the decimal a fixed command gives)."""
    cfg = compose("evaluate", *SMALL)
    library = build_library(OmegaConf.to_object(cfg.tss))
    k = int(np.flatnonzero(np.isclose(library.sequences[:, 0], command).all(axis=1))[0])
    seeds = course_seeds(1_000_123, 0.3)
    ep = Episode(cfg, library, seeds)
    ep.act(1.0, 0.0)  # the trial's warm-up decision
    label = ep.brancher.label(library).costs[k]
    ep.task.close()
    row = run_trial(cfg, library, FixedCommand("fixed", *command), course_seeds(1_000_123, 0.3), 1, warmup=1)
    assert row["decisions"] == 1
    assert row["cost"] == pytest.approx(float(label), rel=1e-6)  # labels are float32
