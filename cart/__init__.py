"""CART: context-aware terrain adaptation for legged robots."""

import os

# Headless software/GPU rendering by default; a user's own choice (osmesa, glfw) wins.
os.environ.setdefault("MUJOCO_GL", "egl")

__version__ = "0.1.0"
