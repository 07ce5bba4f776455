"""cuda backend under the CUDA simulator against the cpu backend (run by test_cuda_simulator.py
with NUMBA_ENABLE_CUDASIM=1): fix wall/region on a cone, side in (z axis) and side out (x
axis, one end of zero radius), through region_wall_cone; and the one-line refusal of a union
wall on cuda. 32 atoms or fewer, 10 steps: the simulator runs each thread as Python."""
import os

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402
from mdgpu.errors import NotSupportedError  # noqa: E402

CONES = """
units lj
lattice fcc 0.8442
region box block -1 3 -1 3 -1 3
create_box 1 box
region lat block 0 1.9 0 1.9 0 1.9
create_atoms 1 region lat
mass 1 1.0
velocity all create 1.2 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
region can cone z 0.75 0.75 1.8 1.5 -0.3 2.0
region tip cone x 0.75 0.75 0.0 0.2 0.6 0.9 side out
fix 1 all nve
fix 2 all wall/region can lj93 1.0 1.0 1.2
fix 3 all wall/region tip harmonic 5.0 1.0 0.8
fix_modify 2 energy yes
thermo_style custom step temp pe etotal press f_2 f_2[1] f_2[3] f_3 f_3[2]
thermo 2
run 10
"""


def test_cone_walls_equal_cpu(tmp_path):
    path = tmp_path / "in.case"
    path.write_text(CONES)
    cpu, gpu = [mdgpu.Simulation.from_lammps(str(path), backend=b) for b in ("cpu", "cuda")]
    assert set(gpu.thermo) == set(cpu.thermo)
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-10)
    for key in ("f_2", "f_3"):  # not vacuous: both walls touch atoms
        assert np.any(np.abs(cpu.thermo[key]) > 1e-8), key


def test_union_wall_refused_on_cuda(tmp_path):
    text = CONES.replace("fix 3 all wall/region tip harmonic 5.0 1.0 0.8",
                         "region u union 2 can can\nfix 3 all wall/region u harmonic 5.0 1.0 0.8")
    text = text.replace(" f_3 f_3[2]", "")
    path = tmp_path / "in.case"
    path.write_text(text)
    with pytest.raises(NotSupportedError, match="union or intersect region on the cuda backend"):
        mdgpu.Simulation.from_lammps(str(path), backend="cuda")
