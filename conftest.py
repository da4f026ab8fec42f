"""Loaded by pytest before any test module: import ``cart`` first so that it selects
MUJOCO_GL=egl before mujoco picks a GL backend (import sorting would put mujoco first)."""

import cart  # noqa: F401
