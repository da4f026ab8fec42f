"""What produced a result: the simulator, learning and numeric libraries and the CPU.

Closed-loop trials on hard courses are chaotic: one machine and installation repeat them
bit for bit, but another MuJoCo release or CPU moves single outcomes, so result files name
the software and hardware they were measured with. Training too: torch picks its CPU kernels by
instruction set (AVX2, AVX512, ...), and the same commit, seed and dataset config have trained
different weights on two machines whose CPUs both read "AMD EPYC" (docs/paradox_go2.md,
"Retrained from today's code").
"""

from __future__ import annotations

import platform
from importlib import metadata
from pathlib import Path

PACKAGES = ("mujoco", "dm-control", "torch", "numpy", "lightning", "onnxruntime")


def cpu_model() -> str:
    """The CPU's model name (Linux ``/proc/cpuinfo``), else what ``platform`` knows."""
    info = Path("/proc/cpuinfo")
    if info.exists():
        for line in info.read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.processor() or platform.machine()


def torch_cpu_kernels() -> str:
    """The instruction set torch's CPU kernels run with here (e.g. ``AVX512``)."""
    import torch  # here, not at module level: importing torch costs a second and most callers never ask

    return str(torch.backends.cpu.get_cpu_capability())


def software() -> dict[str, str]:
    """Installed versions of :data:`PACKAGES`, Python, the machine, its CPU and torch's CPU kernels."""
    out = {}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return {**out, "python": platform.python_version(), "machine": platform.machine(), "cpu": cpu_model(),
            "torch_cpu_kernels": torch_cpu_kernels()}
