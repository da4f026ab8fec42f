from __future__ import annotations

import numpy as np
import pytest
from conftest import compose_walk
from dm_control import composer

from cart.sim import measurements as meas
from cart.sim.control.base import BaseCommand
from cart.sim.fixed_walk import walk
from cart.sim.observations import PROPRIO_DIM
from cart.sim.setup import controller_factory, task_config, world_from_config
from cart.sim.snapshot import restore_snapshot, take_snapshot
from cart.sim.task import TraversalTask


def test_flat_speed_tracks_command(sim_factory):
    sim = sim_factory("terrain=flat")
    cmd = BaseCommand(0.6, 0.0, 0.0, sim.world.robot.h0)
    sim.step(cmd, ticks=100)  # settle into the gait
    forward = []
    for _ in range(500):
        sim.step(cmd)
        forward.append(meas.base_velocity_yaw_frame(sim.data, sim.layout)[0])  # along the heading
    assert float(np.mean(forward)) == pytest.approx(0.6, rel=0.15)


def test_same_seed_bit_identical_other_seed_differs(sim_factory):
    def qpos_after_10s(seed: int) -> np.ndarray:
        sim = sim_factory("terrain=rough", f"seed={seed}")
        sim.step(BaseCommand(0.6, 0.0, 0.0, sim.world.robot.h0), ticks=500)
        return sim.data.qpos.copy()

    a, b, c = qpos_after_10s(3), qpos_after_10s(3), qpos_after_10s(4)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_snapshot_branch_restore_leaves_trajectory_bit_identical(sim_factory):
    cmd = BaseCommand(0.6, 0.0, 0.0, 0.5)
    ref = sim_factory("terrain=rough")
    ref.step(cmd, ticks=300)
    sim = sim_factory("terrain=rough")
    sim.step(cmd, ticks=100)
    snap = take_snapshot(sim.model, sim.data, sim.controller)
    sim.step(BaseCommand(0.2, 0.1, 0.3, 0.45), ticks=40)  # a branch with another command
    restore_snapshot(sim.model, sim.data, sim.controller, snap)
    sim.step(cmd, ticks=200)
    np.testing.assert_array_equal(sim.data.qpos, ref.data.qpos)


def _walk_metrics(*overrides: str) -> dict:
    return walk(compose_walk("terrain=rough", "duration=12", *overrides))


def test_faster_commands_shake_and_slip_more():
    slow, fast = _walk_metrics("alpha=0.3"), _walk_metrics("alpha=1.0")
    assert not slow["fell"] and not fast["fell"]
    assert fast["distance"] > slow["distance"] * 2.5
    assert fast["angular_rate_var"] > slow["angular_rate_var"]
    assert fast["slip"] / fast["time"] > slow["slip"] / slow["time"]  # slip per second


def test_body_height_command_changes_height_and_effort(sim_factory):
    def run(dh: float) -> tuple[float, float]:
        sim = sim_factory("terrain=rough")
        h0 = sim.world.robot.h0
        heights, effort = [], []
        for _ in range(400):
            sim.step(BaseCommand(0.6, 0.0, 0.0, h0 + dh))
            heights.append(sim.data.qpos[2] - float(sim.world.course.height_at(*sim.data.qpos[:2])))
            effort.append(meas.torque_effort(sim.data, sim.layout))
        return float(np.mean(heights[100:])), float(np.mean(effort[100:]))

    (low_h, low_effort), (high_h, high_effort) = run(-0.06), run(0.06)
    assert high_h - low_h > 0.08  # the body really rides higher
    # Crouching bends the knees further, lengthening the weight's lever arm on them.
    assert low_effort > high_effort * 1.1


def test_task_observables_have_paper_shapes():
    cfg = compose_walk("terrain=snow_grass")
    world = world_from_config(cfg)
    task = TraversalTask(world, controller_factory(cfg, world.robot), task_config(cfg))
    task.task_observables["rgbd"].enabled = True
    env = composer.Environment(task, time_limit=1.0, random_state=np.random.RandomState(0),
                               strip_singleton_obs_buffer_dim=True)
    env.reset()
    obs = env.step(np.array([1.0, 0.0])).observation
    assert obs["rgbd"].shape == (4, 72, 128)
    assert obs["height_scan"].shape == (128,)
    assert obs["proprio_window"].shape == (20, PROPRIO_DIM)
    assert obs[f"{world.robot.name}/joint_positions"].shape == (12,)
    assert obs[f"{world.robot.name}/foot_touch"].shape == (4,)
    assert 0.0 < obs["rgbd"][3].max() <= world.robot.camera.depth_max
    assert str(obs["surface_visual"]) == "concrete"  # the flat start tile
