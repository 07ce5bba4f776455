"""cuda backend under the CUDA simulator with thermostats that use a velocity-bias temperature
compute (fix_modify temp): nvt, temp/rescale, temp/csvr, temp/berendsen through compute
temp/deform on a shearing prism (the remove/scale/restore kernel, deform_scale_v), and fix
langevin through temp/partial, temp/com and temp/deform (the device bias buffer), against the
cpu backend (collected by test_cuda_simulator.py with NUMBA_ENABLE_CUDASIM=1; the LAMMPS
comparisons are in test_bias_thermostats.py). 32 atoms, 8 steps: the simulator runs each thread
as Python."""
import os

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402
from mdgpu.errors import NotSupportedError  # noqa: E402

BASE = """
units lj
lattice fcc 0.5
region box prism 0 2 0 2 0 2 0 0 0
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.0 87287 loop geom
pair_style lj/cut 1.5
pair_coeff 1 1 1.0 1.0 1.5
neigh_modify delay 0 every 1 check yes
"""
SHEAR = "fix d all deform 1 xy erate 0.2 remap v\ncompute tb all temp/deform\n"
TAIL = """fix_modify 1 temp tb
thermo_style custom step temp pe etotal press pxy xy
thermo_modify temp tb
thermo 2
run 8
"""
CASES = {
    "nvt_deform": SHEAR + "fix 1 all nvt temp 1.0 1.0 0.1\n",
    "rescale_deform": SHEAR + "fix 0 all nve\nfix 1 all temp/rescale 1 1.3 1.3 0.01 0.7\n",
    "csvr_deform": SHEAR + "fix 0 all nve\nfix 1 all temp/csvr 1.3 1.3 0.05 4321\n",
    "berendsen_deform": SHEAR + "fix 0 all nve\nfix 1 all temp/berendsen 1.3 1.3 0.05\n",
    "langevin_partial": "compute tb all temp/partial 0 1 1\nfix 0 all nve\nfix 1 all langevin 1.3 1.3 0.1 48279\n",
    "langevin_com": "velocity all set 0.5 0.0 0.0 sum yes\ncompute tb all temp/com\nfix 0 all nve\n"
                    "fix 1 all langevin 1.3 1.3 0.1 48279 zero yes\n",
    "langevin_deform": SHEAR + "fix 0 all nve\nfix 1 all langevin 1.3 1.3 0.1 48279\n",
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_cuda_equals_cpu(tmp_path, name):
    path = tmp_path / "in.case"
    path.write_text(BASE + CASES[name] + TAIL)
    cpu, gpu = [mdgpu.Simulation.from_lammps(str(path), backend=b) for b in ("cpu", "cuda")]
    assert set(gpu.thermo) == set(cpu.thermo)
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    np.testing.assert_allclose(gpu.velocities, cpu.velocities, rtol=0, atol=1e-10)
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-10)


def test_langevin_region_bias_refused_on_cuda(tmp_path):
    path = tmp_path / "in.case"
    path.write_text(BASE + "region half block 0 1 INF INF INF INF\ncompute tb all temp/region half\n"
                    "fix 0 all nve\nfix 1 all langevin 1.3 1.3 0.1 48279\n" + TAIL)
    with pytest.raises(NotSupportedError, match=":20: run: fix langevin with compute temp/region is not supported by "
                                                "mdgpu on a device backend$"):
        mdgpu.Simulation.from_lammps(str(path), backend="cuda")
