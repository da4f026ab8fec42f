"""An mp4 of a run from a camera that follows the robot."""

from __future__ import annotations

from pathlib import Path

import imageio.v2 as imageio
import mujoco
import numpy as np

from cart.sim.rendering import make_renderer
from cart.sim.robot import RobotLayout


class FollowVideo:
    """Captures frames at ``fps`` from a tracking camera behind and beside the robot."""

    def __init__(self, model: mujoco.MjModel, layout: RobotLayout, fps: int = 25, height: int = 360,
                 width: int = 640) -> None:
        self._renderer = make_renderer(model, height, width)
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        self._camera.trackbodyid = layout.trunk_body
        self._camera.distance, self._camera.azimuth, self._camera.elevation = 2.5, 135.0, -20.0
        self._period = 1.0 / fps
        self._next = 0.0
        self.fps = fps
        self.frames: list[np.ndarray] = []

    def maybe_capture(self, data: mujoco.MjData) -> None:
        if data.time + 1e-9 < self._next:
            return
        self._next += self._period
        self._renderer.update_scene(data, camera=self._camera)
        self.frames.append(self._renderer.render().copy())

    def save(self, path: Path) -> Path:
        path.parent.mkdir(parents=True, exist_ok=True)
        imageio.mimsave(path, self.frames, fps=self.fps, macro_block_size=8)
        return path
