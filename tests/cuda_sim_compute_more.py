"""cuda backend under the CUDA simulator with compute-more's styles (velocity with a bias,
temp/ramp, temp/profile, reduce, reduce/region, heat/flux, c_ID[*], f_ID[i] of force fixes,
a wall's energy in pe through fix_modify energy yes), against the cpu backend (run by
test_computes_more.py in a subprocess with NUMBA_ENABLE_CUDASIM=1). Tiny: 32 atoms, 10 steps."""
import os

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402

TEXT = """
units lj
lattice fcc 0.8442
region box block 0 2 0 2 0 2
create_box 1 box
create_atoms 1 box
mass 1 1.0
region lower block INF INF INF INF INF 1.0
group lower region lower
group upper subtract all lower
displace_atoms all random 0.05 0.05 0.05 8812 units box
velocity all ramp vx -0.5 0.5 z 0.0 2.0
compute tm all temp/ramp vx -0.5 0.5 z 0.0 2.0
compute tf all temp/profile 1 0 0 z 2
velocity all create 1.2 4928 temp tm bias yes
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
neigh_modify delay 0 every 1 check yes
compute ke all ke/atom
compute pe all pe/atom
compute st all stress/atom NULL virial
compute flux all heat/flux ke pe st
compute rs lower reduce max x vx c_pe replace 1 2
compute rr all reduce/region lower ave c_st[*]
fix 1 all nve
fix 2 lower addforce 0.1 0.0 0.0
fix 3 upper aveforce NULL NULL -0.05
fix 5 all wall/harmonic xlo -0.5 2.0 1.0 1.0 pbc yes
fix_modify 5 energy yes
thermo_style custom step temp pe c_tm c_tf c_flux[*] c_rs[*] c_rr[1] c_rr[6] f_2[1] f_3[3] f_5
thermo 5
run 10
"""


def _run(tmp_path, backend):
    path = tmp_path / f"in.{backend}"
    path.write_text(TEXT)
    return mdgpu.Simulation.from_lammps(str(path), backend=backend)


def test_cuda_equals_cpu(tmp_path):
    cpu, gpu = _run(tmp_path, "cpu"), _run(tmp_path, "cuda")
    assert set(gpu.thermo) == set(cpu.thermo) and len(cpu.thermo["c_flux[6]"]) == 3
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-9, atol=1e-12, err_msg=key)
    np.testing.assert_allclose(gpu.velocities, cpu.velocities, rtol=0, atol=1e-10)
