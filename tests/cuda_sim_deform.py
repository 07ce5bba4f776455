"""cuda backend under the CUDA simulator with fix deform (orthogonal box, remap x and none),
against the cpu backend (collected by test_cuda_simulator.py with NUMBA_ENABLE_CUDASIM=1);
and the cuda refusals (tilted box, remap v, nvt/sllod). Tiny systems: the simulator runs each
thread as Python."""
import os

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402
from mdgpu.errors import NotSupportedError  # noqa: E402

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

PRISM = """
units lj
lattice fcc 0.8442
region box prism 0 3 0 3 0 3 0 0 0
create_box 1 box
create_atoms 1 box
mass 1 1.0
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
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


@pytest.mark.parametrize("text,msg", [
    (PRISM + "fix 1 all nve\nfix 2 all deform 1 xy erate 0.1\nrun 2",
     "fix deform of a triclinic box is not supported on the cuda backend yet"),
    (PRISM + "fix 1 all nve\nfix 2 all deform 1 x erate 0.1 remap v\nrun 2",
     "fix deform remap v is not supported on the cuda backend yet"),
])
def test_cuda_refusals(tmp_path, text, msg):
    path = tmp_path / "in.case"
    path.write_text(text)
    with pytest.raises(NotSupportedError) as err:
        mdgpu.Simulation.from_lammps(str(path), backend="cuda")
    assert str(err.value).endswith(msg)
