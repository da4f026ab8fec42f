"""Stairs: the tile's shape, and the terrain-aware trot (controller=trot_terrain) that climbs them."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import compose_walk

from cart.config.schema import GeneratorRanges
from cart.sim.fixed_walk import walk
from cart.sim.terrain.generators import stairs


def _profile(seed: int, difficulty: float = 0.5, length: float = 2.0, res: float = 0.04) -> np.ndarray:
    nx = int(round(length / res)) + 1
    return stairs(np.random.default_rng(seed), 3, nx, res, difficulty, GeneratorRanges())[0]


def test_stairs_tile_is_a_flight_up_a_landing_and_a_flight_down():
    h = _profile(0)
    top = int(np.argmax(h))
    assert np.all(np.diff(h[:top + 1]) >= 0) and np.all(np.diff(h[top:]) <= 0)
    risers = np.diff(h)[np.abs(np.diff(h)) > 1e-9]
    assert len(risers) >= 4 and np.allclose(np.abs(risers), abs(risers[0]))  # equal risers, up and down
    landing = np.count_nonzero(np.isclose(h, h.max())) * 0.04
    assert landing > 0.3  # a landing to stand on, not a one-cell ridge between the flights
    assert h[0] == h[-1] == 0.0


def test_stairs_vary_with_the_seed():
    rises = {round(float(np.abs(np.diff(_profile(seed))).max()), 4) for seed in range(4)}
    assert len(rises) == 4


def _terrain_trot(sim_factory, *overrides: str):
    sim = sim_factory("terrain=stairs", "controller=trot_terrain", "difficulty=0.5", *overrides)
    sim.controller.set_height_map(sim.world.course.height_at)
    return sim


def test_footholds_move_off_step_edges(sim_factory):
    sim = _terrain_trot(sim_factory)
    ctl, course = sim.controller, sim.world.course
    row = course.heights[course.heights.shape[0] // 2]
    x = course.x_origin + np.arange(len(row)) * course.resolution
    riser = float(x[np.nonzero(np.diff(row) > 0.01)[0][0] + 1])  # first riser's world x
    base = np.array([[riser - 0.3, 0.0, 0.6]])
    one = np.ones((1, 1))
    for offset in (-0.08, -0.02, 0.02, 0.08):  # footholds just before and just past the riser
        hold_x = np.full((1, 4), 0.3 + offset)
        shifted = hold_x + ctl._edge_shift(base, one, 0 * one, hold_x, np.zeros((1, 4)), np.ones((1, 4), dtype=bool))
        for leg in range(4):
            probe = base[0, 0] + shifted[0, leg] + ctl._edge_probe[leg]
            heights = course.height_at(probe, np.zeros_like(probe))
            assert np.ptp(heights) <= ctl.cfg.edge_tolerance, (offset, leg, probe)


def test_blind_trot_ignores_the_height_map(sim_factory):
    def ctrl_after(*overrides: str) -> np.ndarray:
        sim = sim_factory("terrain=stairs", "difficulty=0.5", *overrides)
        sim.controller.set_height_map(sim.world.course.height_at)
        from cart.sim.control.base import BaseCommand

        command = BaseCommand(vx=0.6, body_height=sim.world.robot.h0)
        sim.step(command, 100)
        return sim.data.qpos.copy()

    blind = ctrl_after()
    np.testing.assert_array_equal(blind, ctrl_after())  # deterministic
    assert not np.array_equal(blind, ctrl_after("controller=trot_terrain"))


@pytest.mark.slow
@pytest.mark.parametrize("terrain,difficulty", [("stairs", 0.4), ("mixed", 0.35)])
def test_terrain_aware_trot_crosses_stairs_and_mixed(terrain, difficulty):
    crossed = [walk(compose_walk(f"terrain={terrain}", "controller=trot_terrain", f"difficulty={difficulty}",
                                 "speed=0.6", "duration=40", f"seed={seed}"))["success"] for seed in range(4)]
    assert sum(crossed) >= 3, crossed
