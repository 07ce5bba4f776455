"""cuda backend under the CUDA simulator with fix deform (orthogonal box, remap x and none),
against the cpu backend (collected by test_cuda_simulator.py with NUMBA_ENABLE_CUDASIM=1); a
tilted box, remap v and nvt/sllod are in cuda_sim_cudatri.py. Tiny systems: the simulator runs
each thread as Python."""
import os

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402

# 108 atoms; every dimension changes (final, scale every 2 steps, vel), then remap none
BOX = """
units lj
lattice fcc 0.8442
region box block 0 3 0 3 0 3
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.2 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
neigh_modify delay 0 every 1 check yes
fix 1 all nve
fix 2 all deform 1 x final 0.0 5.4 y scale 0.97 z vel 0.3 units box
thermo_style custom step temp pe etotal press pxx pyy lx ly lz vol
thermo 3
run 9
unfix 2
fix 3 all deform 2 x erate 0.02 remap none
run 6
"""

def test_cuda_equals_cpu(tmp_path):
    path = tmp_path / "in.case"
    path.write_text(BOX)
    cpu, gpu = [mdgpu.Simulation.from_lammps(str(path), backend=b) for b in ("cpu", "cuda")]
    assert set(gpu.thermo) == set(cpu.thermo)
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-10)
    np.testing.assert_allclose(gpu.box.lo, cpu.box.lo, rtol=0, atol=1e-12)
    np.testing.assert_allclose(gpu.box.hi, cpu.box.hi, rtol=0, atol=1e-12)

