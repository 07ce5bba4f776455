"""Restart files on the cuda backend under the CUDA simulator (run by test_restart.py in a
subprocess with NUMBA_ENABLE_CUDASIM=1): a save on the device and a load onto it continue the
uninterrupted run (to rounding: the device rebuilds its list from the current positions), the
thermostat chain and langevin's stream included; a cuda file loads on cpu. Tiny system."""
import os

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

from mdgpu import Simulation  # noqa: E402

TEXT = """units lj
lattice fcc 0.8442
region box block 0 2 0 2 0 2
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.44 87287 loop geom
pair_style lj/cut 1.5
pair_coeff 1 1 1.0 1.0 1.5
thermo 5
fix 1 all nvt temp 1.0 1.0 0.5
fix 2 all langevin 1.0 1.0 1.0 48279
"""


def test_cuda_save_load_continues(tmp_path):
    whole = Simulation.from_string(TEXT, backend="cuda").run(12)
    part = Simulation.from_string(TEXT, backend="cuda").run(6)
    part.save(tmp_path / "c.restart")
    resumed = Simulation.load(tmp_path / "c.restart", backend="cuda").run(6)
    assert np.allclose(resumed.positions, whole.positions, rtol=0, atol=1e-9)
    assert np.allclose(resumed.velocities, whole.velocities, rtol=0, atol=1e-9)
    on_cpu = Simulation.load(tmp_path / "c.restart", backend="cpu").run(6)
    assert np.allclose(on_cpu.positions, whole.positions, rtol=0, atol=1e-9)
