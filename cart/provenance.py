"""What produced a result: the simulator, learning and numeric libraries and the CPU.

Closed-loop trials on hard courses are chaotic: one machine and installation repeat them
bit for bit, but another MuJoCo release or CPU moves single outcomes, so result files name
the software and hardware they were measured with.
"""

from __future__ import annotations

import platform
from importlib import metadata
from pathlib import Path

PACKAGES = ("mujoco", "dm-control", "torch", "numpy")


def cpu_model() -> str:
    """The CPU's model name (Linux ``/proc/cpuinfo``), else what ``platform`` knows."""
    info = Path("/proc/cpuinfo")
    if info.exists():
        for line in info.read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.processor() or platform.machine()


def software() -> dict[str, str]:
    """Installed versions of :data:`PACKAGES`, Python, the machine and its CPU."""
    out = {}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return {**out, "python": platform.python_version(), "machine": platform.machine(), "cpu": cpu_model()}
