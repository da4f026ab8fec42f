"""Videos a person can read: shadows, a ground grid that follows the terrain, a caption."""

from __future__ import annotations

import mujoco
import numpy as np
from conftest import compose

from cart.sim.setup import world_from_config
from cart.sim.video import GRID_STEP, FollowVideo, grid_segments
from cart.sim.world import place_robot


def _scene():
    cfg = compose("walk", "terrain=boxes", "difficulty=0.5")
    world = world_from_config(cfg)
    physics, layout = world.compile()
    m, d = physics.model.ptr, physics.data.ptr
    place_robot(m, d, layout, world.course, np.tile([0.0, 0.7, -1.4], 4), world.robot.h0, x=world.course.start_x + 3)
    return world, m, d, layout


def test_the_grid_lies_on_the_ground():
    world, _, d, layout = _scene()
    x, y = d.qpos[layout.free_qpos:layout.free_qpos + 2]
    segments = grid_segments(world.course, float(x), float(y))
    points = segments.reshape(-1, 3)
    ground = world.course.height_at(points[:, 0], points[:, 1])
    assert np.allclose(points[:, 2], ground + 0.003)
    assert np.ptp(points[:, 2]) > 0.03  # boxes at 0.5: the grid climbs them
    on_lines = np.isclose(np.mod(points[:, 1] + 1e-9, GRID_STEP), 0, atol=1e-6) | \
        np.isclose(np.mod(points[:, 0] + 1e-9, GRID_STEP), 0, atol=1e-6)
    assert on_lines.all()


def test_readable_frames_differ_from_plain_ones_and_leave_the_model_alone():
    world, m, d, layout = _scene()
    shadows = m.vis.quality.shadowsize
    plain = FollowVideo(m, layout, readable=False).render(d)
    readable = FollowVideo(m, layout, course=world.course, distance=2.0).render(d, "alpha 0.80")
    assert m.vis.quality.shadowsize == shadows  # the trunk camera's renderers stay shadow-free
    assert plain.shape == readable.shape == (360, 640, 3)
    assert readable[:18].mean() < plain[:18].mean() - 40  # the caption band
    assert np.abs(readable[18:].astype(int) - plain[18:]).mean() > 5  # light, shadows, grid
    mujoco.mj_forward(m, d)
