"""Robotics logs: ROS 2 message layouts, MCAP and Rerun files, and the topic map.

Nothing here imports MuJoCo or torch: a log is read and written the same way whether it
came from the simulator or from a real robot (``cart.sim.trial_recording`` writes trials,
``cart.eval.replay`` runs CART over a log).
"""

from __future__ import annotations

import importlib.util

from cart.errors import ConfigError

RECORD_KINDS = ("none", "mcap", "rerun")
_PACKAGES = {"mcap": "mcap_ros2", "rerun": "rerun"}


def check_record(kind: str) -> None:
    """``record``: one of RECORD_KINDS, its library installed (checked before any trial runs)."""
    if kind not in RECORD_KINDS:
        raise ConfigError(f"record={kind!r}: allowed: {', '.join(RECORD_KINDS)}")
    module = _PACKAGES.get(kind)
    if module is not None and importlib.util.find_spec(module) is None:
        raise ConfigError(f'record={kind}: needs the {module} package; install it with pip install -e ".[logs]"')
