from __future__ import annotations

import mujoco
import numpy as np
import pytest
from conftest import compose_walk
from omegaconf import OmegaConf

from cart.sim.rendering import make_renderer
from cart.sim.terrain.course import build_course


def _course(terrain: str, difficulty: float, seed: int):
    cfg = compose_walk(f"terrain={terrain}")
    return build_course(OmegaConf.to_object(cfg.terrain), difficulty, seed)


def test_same_seed_same_raster_other_seed_other_terrain():
    a, b, c = _course("rough", 0.5, 1), _course("rough", 0.5, 1), _course("rough", 0.5, 2)
    np.testing.assert_array_equal(a.heights, b.heights)
    assert not np.array_equal(a.heights, c.heights)


@pytest.mark.parametrize("terrain", ["rough", "boxes", "slope_up", "slope_down", "stairs"])
def test_difficulty_makes_terrain_harder(terrain):
    def relief(course):
        body = course.heights[:, course.tiles[1].col0:course.tiles[-1].col0]
        return float(np.abs(np.diff(body, axis=1)).max() + np.ptp(body))

    assert relief(_course(terrain, 0.9, 0)) > relief(_course(terrain, 0.1, 0)) * 1.5


def test_raster_matches_physics_heightfield(sim_factory):
    sim = sim_factory("terrain=mixed", "difficulty=0.5")
    course, m, d = sim.world.course, sim.model, sim.data
    rng = np.random.default_rng(0)
    geom = np.zeros(1, dtype=np.int32)
    group = np.array([1, 0, 0, 0, 0, 0], dtype=np.uint8)  # terrain geoms are in group 0
    errors = []
    for _ in range(200):
        x, y = rng.uniform(0.3, course.length - 0.3), rng.uniform(-1.5, 1.5)
        dist = mujoco.mj_ray(m, d, np.array([x, y, 10.0]), np.array([0, 0, -1.0]), group, 1, -1, geom)
        errors.append(10.0 - dist - float(course.height_at(x, y)))
    # Bilinear raster vs MuJoCo's triangulated cells: equal up to the cell's curvature.
    assert np.median(np.abs(errors)) < 0.005


def test_snow_grass_has_all_three_tile_kinds():
    course = _course("snow_grass", 0.3, 0)
    pairs = {(t.visual, t.physical) for t in course.tiles[1:-1]}
    assert pairs == {("snow", "snow"), ("grass", "grass"), ("snow", "grass")}
    paradox = next(t for t in course.tiles if (t.visual, t.physical) == ("snow", "grass"))
    assert course.surface_at((paradox.x0 + paradox.x1) / 2, 0.0) == ("snow", "grass")


def test_snow_looking_grass_renders_snow_and_has_grass_friction(sim_factory):
    sim = sim_factory("terrain=snow_grass")
    course, m, d = sim.world.course, sim.model, sim.data
    cfg = sim.cfg.surfaces
    index = {(t.visual, t.physical): i for i, t in enumerate(course.tiles)}
    paradox, grass = index[("snow", "grass")], index[("grass", "grass")]
    geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"tile{paradox}")
    assert m.geom_friction[geom][0] == pytest.approx(cfg.physical.grass.friction)
    np.testing.assert_allclose(m.geom_solref[geom], cfg.physical.grass.solref)
    renderer = make_renderer(m, 64, 64)

    def mean_colour(tile_index: int) -> np.ndarray:
        tile = course.tiles[tile_index]
        cam = mujoco.MjvCamera()
        cam.lookat[:] = [(tile.x0 + tile.x1) / 2, 0.0, 0.0]
        cam.distance, cam.elevation, cam.azimuth = 1.0, -90.0, 0.0
        renderer.update_scene(d, camera=cam)
        return renderer.render().reshape(-1, 3).mean(axis=0) / 255.0

    snowy, green = mean_colour(paradox), mean_colour(grass)
    assert snowy.min() > 0.6 and np.ptp(snowy) < 0.15  # bright and grey-white
    assert green[1] > green[0] and green[1] > green[2]  # grass renders green
    renderer.close()
