"""Off-screen RGB-D rendering of the trunk camera (and a follow camera for videos)."""

from __future__ import annotations

import os
import sys

import mujoco
import numpy as np

from cart.errors import ConfigError


class RenderingError(ConfigError):
    """Rendering could not start; the message names MUJOCO_GL and what to try."""


def make_renderer(model: mujoco.MjModel, height: int, width: int) -> mujoco.Renderer:
    try:
        return mujoco.Renderer(model, height=height, width=width)
    except Exception as err:  # the GL backends raise assorted types
        backend = os.environ.get("MUJOCO_GL", "<unset>")
        # mujoco fixes its backend when first imported; a mismatch means it came before cart.
        seen = getattr(sys.modules.get("mujoco.rendering.classic.gl_context"), "_MUJOCO_GL", backend)
        hint = "" if seen == backend else (
            f"; mujoco was imported while MUJOCO_GL was {seen or '<unset>'!r}: import cart before mujoco, "
            "or export MUJOCO_GL before starting Python")
        raise RenderingError(
            f"rendering failed with MUJOCO_GL={backend} ({type(err).__name__}: {err}); try MUJOCO_GL=egl "
            f"(GPU or software EGL, needs libegl1), MUJOCO_GL=osmesa (needs libosmesa6), or MUJOCO_GL=glfw "
            f"with a display{hint}"
        ) from err


class RgbdCamera:
    """Renders (4, H, W): uint8 RGB channels and depth in metres clipped to ``depth_max``."""

    def __init__(self, model: mujoco.MjModel, camera: int | str, height: int, width: int,
                 depth_max: float) -> None:
        self.camera = camera
        self.depth_max = depth_max
        self._rgb = make_renderer(model, height, width)
        self._depth = make_renderer(model, height, width)
        self._depth.enable_depth_rendering()
        self._scene_option = mujoco.MjvOption()

    def render(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """RGB (3, H, W) uint8 and depth (H, W) float32 metres."""
        self._rgb.update_scene(data, camera=self.camera, scene_option=self._scene_option)
        rgb = self._rgb.render()
        self._depth.update_scene(data, camera=self.camera, scene_option=self._scene_option)
        depth = np.minimum(self._depth.render(), self.depth_max).astype(np.float32)
        return np.ascontiguousarray(rgb.transpose(2, 0, 1)), depth

    def close(self) -> None:
        self._rgb.close()
        self._depth.close()
