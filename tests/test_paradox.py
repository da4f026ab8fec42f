"""The visual-texture paradox: seed-varying courses, disguised tiles, per-tile physics, and the
pure analysis of commands per look/feel surface (cart.experiments.paradox)."""

from __future__ import annotations

import math
from collections import Counter

import mujoco
import numpy as np
import pytest
from conftest import compose, compose_walk
from omegaconf import OmegaConf

from cart.data.generation import dataset_spec, spec_hash
from cart.experiments import paradox
from cart.sim.terrain.course import build_course
from cart.tss import build_library


def _course(*overrides: str, difficulty: float = 0.3, seed: int = 0):
    cfg = compose_walk(*overrides)
    return build_course(OmegaConf.to_object(cfg.terrain), difficulty, seed)


def _surfaces(course) -> list[tuple[str, str]]:
    return [(t.visual, t.physical) for t in course.tiles[1:-1]]


@pytest.mark.parametrize("terrain", ["snow_grass", "grass_ice"])
def test_paradox_courses_vary_with_the_seed_and_hold_every_surface_equally(terrain):
    a, b = _course(f"terrain={terrain}", seed=0), _course(f"terrain={terrain}", seed=1)
    for course in (a, b):
        assert set(Counter(_surfaces(course)).values()) == {2}  # shuffle: 6 tiles, 3 surfaces, twice each
        lengths = [t.x1 - t.x0 for t in course.tiles[1:-1]]
        assert all(1.5 - 0.04 <= x <= 2.5 + 0.04 for x in lengths) and len(set(lengths)) > 1
    assert _surfaces(a) != _surfaces(b) or [t.x1 for t in a.tiles] != [t.x1 for t in b.tiles]


def test_paradox_rate_disguises_tiles_and_enters_the_dataset_hash():
    always = _course("terrain=paradox_train", "terrain.paradox_rate=1.0")
    assert all(v != p for v, p in _surfaces(always))  # every tile under another look
    assert {p for _, p in _surfaces(always)} <= {"snow", "grass", "ice"}
    never = _course("terrain=paradox_train", "terrain.paradox_rate=0.0")
    assert all(v == p for v, p in _surfaces(never))

    def spec(*overrides: str) -> dict:
        train = compose("train", *overrides)
        return dataset_spec(train, build_library(OmegaConf.to_object(train.tss)))

    assert spec_hash(spec("terrain=paradox_train")) != spec_hash(spec("terrain=paradox_train",
                                                                      "terrain.paradox_rate=0.1"))
    default = spec("terrain=rough")  # options at their defaults stay out: old datasets keep their hashes
    assert "paradox_rate" not in default["terrain"] and "terrain_aware" not in default["controller"]
    assert spec("terrain=stairs")["terrain"]["stairs_tile"] == 2  # the new stairs tile: new hashes


def test_grass_looking_ice_renders_grass_and_has_ice_friction(sim_factory):
    sim = sim_factory("terrain=grass_ice")
    m, course, cfg = sim.model, sim.world.course, sim.cfg.surfaces
    for i, tile in enumerate(course.tiles):
        geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"tile{i}")
        assert m.geom_friction[geom][0] == pytest.approx(cfg.physical[tile.physical].friction)
        np.testing.assert_allclose(m.geom_solref[geom], cfg.physical[tile.physical].solref)  # softness
        np.testing.assert_allclose(m.geom_solimp[geom], cfg.physical[tile.physical].solimp)
        assert int(m.geom_matid[geom]) == mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_MATERIAL, f"visual_{tile.visual}")
    assert ("grass", "ice") in _surfaces(course)


def _row(surfaces: list[str], commands: list[tuple[float, float]], **metrics) -> dict:
    return {"surface_profile": surfaces, "alpha_profile": [c[0] for c in commands],
            "dh_profile": [c[1] for c in commands], **metrics}


def test_command_table_and_switch_latency_on_a_hand_example():
    fast, slow = (1.0, 0.04), (0.6, 0.0)
    row = _row(["grass/grass", "grass/grass", "grass/ice", "grass/ice", "grass/ice", "ice/ice", "ice/ice",
                "grass/ice", "grass/ice"],
               [fast, fast, fast, fast, slow, slow, slow, fast, fast])
    table = paradox.command_table([row])
    assert table["grass/grass"]["command"] == [1.0, 0.04] and table["ice/ice"]["command"] == [0.6, 0.0]
    assert table["grass/ice"]["share"] == pytest.approx(4 / 5)
    assert table["ice/ice"]["mean_alpha"] == pytest.approx(0.6)
    reference = paradox.natural_commands(table)
    assert reference == {"grass": (1.0, 0.04), "ice": (0.6, 0.0)}
    latencies = paradox.follow_latencies([row], reference)
    assert latencies[0] == 2.0 and math.isnan(latencies[1])  # switched after 2; the second visit never
    assert paradox.switch_fraction(latencies) == 0.5
    same = {"grass": (1.0, 0.04), "ice": (1.0, 0.04)}  # one command on both classes: nothing to follow
    assert paradox.follow_latencies([row], same) == [] and math.isnan(paradox.switch_fraction([]))
    assert paradox.switch_fraction([3.0]) == 0.0
    m = paradox.method_metrics([{**row, "time": 10.0, "slip": 2.0, "fell": True, "success": False,
                                 "angular_rate_var": 0.3},
                                {**row, "time": 20.0, "slip": 2.0, "fell": False, "success": True,
                                 "angular_rate_var": 0.1}])
    assert m == pytest.approx({"time": 15.0, "slip": 0.15, "fell": 0.5, "success": 0.5, "angular_rate_var": 0.2})
