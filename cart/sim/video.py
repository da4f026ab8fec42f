"""An mp4 of a run from a chase camera, lit and marked so that a person can read it.

Only videos pay for this (the trunk camera CART sees stays flat-lit and fast): a key
light that casts shadows, a 0.25 m grid of lines draped over the ground around the robot
(so centimetres of relief and the feet's clearance show) on tiles drawn in their look,
and a caption with the time and the current command. ``readable=False`` gives the plain frame, for the render-cost
benchmark (benchmarks/recording_overhead.py).
"""

from __future__ import annotations

from pathlib import Path

import imageio.v2 as imageio
import mujoco
import numpy as np
from PIL import Image, ImageDraw

from cart.sim.rendering import make_renderer
from cart.sim.robot import RobotLayout
from cart.sim.terrain.course import TerrainCourse

SHADOW_MAP = 2048
GRID_STEP = 0.25  # m between grid lines
GRID_REACH = 2.5  # m of grid around the robot
GRID_SEGMENT = 0.1  # m: lines follow the ground at this resolution
GRID_RGBA = np.array([0.1, 0.1, 0.1, 0.55], dtype=np.float32)


def grid_segments(course: TerrainCourse, x: float, y: float) -> np.ndarray:
    """(N, 2, 3) line segments of a ground-following grid around (x, y), 3 mm above the ground."""
    gx = np.arange(np.floor((x - GRID_REACH) / GRID_STEP), np.ceil((x + GRID_REACH) / GRID_STEP) + 1) * GRID_STEP
    half = np.floor(min(course.half_width, GRID_REACH) / GRID_STEP) * GRID_STEP
    gy = np.arange(-half, half + 1e-9, GRID_STEP)
    fine_x = np.arange(gx[0], gx[-1] + 1e-9, GRID_SEGMENT)
    fine_y = np.arange(gy[0], gy[-1] + 1e-9, GRID_SEGMENT)
    polylines = [np.stack([fine_x, np.full_like(fine_x, c)], 1) for c in gy]  # constant y, along x
    polylines += [np.stack([np.full_like(fine_y, c), fine_y], 1) for c in gx]  # constant x, along y
    xy = np.concatenate([np.stack([p[:-1], p[1:]], axis=1) for p in polylines])  # (N, 2, 2)
    z = course.height_at(xy[..., 0].ravel(), xy[..., 1].ravel()).reshape(xy.shape[:2]) + 0.003
    return np.concatenate([xy, z[..., None]], axis=-1)


class FollowVideo:
    """Captures frames at ``fps`` from a camera that tracks the trunk from behind and beside."""

    def __init__(self, model: mujoco.MjModel, layout: RobotLayout, fps: int = 25, height: int = 360,
                 width: int = 640, distance: float = 2.5, readable: bool = True,
                 course: TerrainCourse | None = None) -> None:
        self.readable, self.course, self.layout = readable, course, layout
        shadows = model.vis.quality.shadowsize
        if readable:  # the shadow map is sized when a renderer is made: only this one gets it
            model.vis.quality.shadowsize = SHADOW_MAP
        try:
            self._renderer = make_renderer(model, height, width)
        finally:
            model.vis.quality.shadowsize = shadows
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        self._camera.trackbodyid = layout.trunk_body
        self._camera.distance, self._camera.azimuth, self._camera.elevation = float(distance), 135.0, -20.0
        self._period = 1.0 / fps
        self._next = 0.0
        self.fps = fps
        self.frames: list[np.ndarray] = []

    def _dress(self, scene: mujoco.MjvScene, data: mujoco.MjData) -> None:
        """Key light with shadows and the ground grid (the scene only, never the model)."""
        scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = True
        for i in range(scene.nlight):
            light = scene.lights[i]
            if light.type == mujoco.mjtLightType.mjLIGHT_DIRECTIONAL and not light.headlight:
                light.castshadow = True
                light.diffuse[:] = 0.75
        if self.course is None:
            return
        q = self.layout.free_qpos
        for a, b in grid_segments(self.course, float(data.qpos[q]), float(data.qpos[q + 1])):
            if scene.ngeom >= scene.maxgeom:
                break
            g = scene.geoms[scene.ngeom]
            mujoco.mjv_initGeom(g, mujoco.mjtGeom.mjGEOM_LINE, np.zeros(3), np.zeros(3), np.zeros(9), GRID_RGBA)
            mujoco.mjv_connector(g, mujoco.mjtGeom.mjGEOM_LINE, 1.5, a, b)
            scene.ngeom += 1

    def render(self, data: mujoco.MjData, caption: str = "") -> np.ndarray:
        self._renderer.update_scene(data, camera=self._camera)
        if self.readable:
            self._dress(self._renderer.scene, data)
        frame = self._renderer.render().copy()
        return caption_frame(frame, f"t {data.time:5.1f} s  {caption}") if self.readable else frame

    def maybe_capture(self, data: mujoco.MjData, caption: str = "") -> None:
        if data.time + 1e-9 < self._next:
            return
        self._next += self._period
        self.frames.append(self.render(data, caption))

    def save(self, path: Path) -> Path:
        path.parent.mkdir(parents=True, exist_ok=True)
        imageio.mimsave(path, self.frames, fps=self.fps, macro_block_size=8)
        return path

    def close(self) -> None:
        self._renderer.close()


def caption_frame(frame: np.ndarray, text: str) -> np.ndarray:
    """``frame`` with ``text`` on a dark band along its top."""
    img = Image.fromarray(frame)
    draw = ImageDraw.Draw(img, "RGBA")
    draw.rectangle([0, 0, img.width, 18], fill=(0, 0, 0, 150))
    draw.text((6, 3), text, fill=(255, 255, 255, 255))
    return np.asarray(img)
