"""cuda backend under the CUDA simulator in a triclinic box (lamda cells, h-matrix image
shifts, LAMMPS's lamda pbc) against the cpu backend; run by test_triclinic.py in a subprocess
with NUMBA_ENABLE_CUDASIM=1. Tiny: 2x2x3 fcc cells (48 atoms), 16 steps."""
import os

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402

LIQUID = """
units lj
lattice fcc 0.8442
region box prism 0 2 0 2 0 3 0.9 -0.6 0.5
create_box 2 box
create_atoms 1 box basis 2 2
mass * 1.0
velocity all create 2.5 87287 loop geom
pair_style lj/cut 1.8
pair_coeff * * 1.0 1.0 1.8
pair_coeff 1 2 1.1 0.9 1.6
neigh_modify delay 0 every 1 check yes
fix 1 all nve
thermo_style custom step temp pe press pxx pxy vol
thermo 4
run 16
"""


def test_cuda_equals_cpu_in_a_prism(tmp_path):
    path = tmp_path / "in.case"
    path.write_text(LIQUID)
    cpu, gpu = [mdgpu.Simulation.from_lammps(str(path), backend=b) for b in ("cpu", "cuda")]
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-10)
    np.testing.assert_array_equal(gpu.state.image[np.argsort(gpu.state.ids)],
                                  cpu.state.image[np.argsort(cpu.state.ids)])
    assert np.abs(cpu.state.image).max() > 0  # atoms crossed the tilted faces
