"""Result files and run records name the software and CPU they were measured with."""

from __future__ import annotations

import mujoco
import numpy as np
import torch

from cart.provenance import PACKAGES, software


def test_software_names_the_installed_versions():
    s = software()
    assert set(PACKAGES) <= set(s) and {"python", "machine", "cpu"} <= set(s)
    assert s["mujoco"] == mujoco.__version__ and s["numpy"] == np.__version__ and s["torch"] == torch.__version__
    assert s["cpu"]
    # the model name alone does not say which kernels torch trains with
    assert s["torch_cpu_kernels"] == torch.backends.cpu.get_cpu_capability()
