"""cuda backend under the CUDA simulator (run by test_cuda_simulator.py): a barostat that
shrinks a dilute box by a third, its z length below the list cutoff, matches the cpu backend
with thermo every 2 steps and with thermo at the run's ends only (the device re-grids at
every build; the host widens the image codes at a sync where the box came near them)."""
import os

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402

# 24 atoms at rho 0.15 in a box of 3 x 2 x 1 cells of the 2.3 list cutoff (each 1.3 times
# it); P* 1 with Pdamp 0.1 compresses it by 31% in a length in 20 steps (at most 5% between
# two thermo steps): x re-grids to 2 cells and y to 1 before either falls below the cutoff.
GAS = """
units lj
lattice fcc 0.15
region box block 0 3 0 2 0 1
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 2.0 4928 loop geom
pair_style lj/cut 2.0
pair_coeff 1 1 1.0 1.0 2.0
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
fix 1 all npt temp 2.0 2.0 0.1 iso 1.0 1.0 0.1
thermo_style custom step temp pe press vol lx ecouple econserve
thermo 2
run 20
"""


def test_shrinking_box_regrids_and_matches_cpu(tmp_path):
    path = tmp_path / "in.gas"
    path.write_text(GAS)
    cpu = mdgpu.Simulation.from_lammps(str(path), backend="cpu")
    gpu = mdgpu.Simulation.from_lammps(str(path), backend="cuda")
    shrink = cpu.box.lengths / cpu.thermo["Lx"][0]
    assert shrink[0] < 0.75, shrink
    assert gpu.backend.grid_changes >= 1 and gpu.backend.grid.smax >= 2
    assert tuple(gpu.backend.grid.nc) != (3, 2, 1)
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-10)


def test_a_fast_shrink_between_syncs_runs_on_the_device(tmp_path):
    """Refused before the device re-grid (regrid.py): thermo at steps 0 and 20 only, z's
    single cell falls below the list cutoff in between. The image codes made at set-up hold
    a shrink to half the lengths, and the device re-grids at every build: no host re-grid."""
    path = tmp_path / "in.gas"
    path.write_text(GAS.replace("thermo 2", "thermo 20"))
    cpu = mdgpu.Simulation.from_lammps(str(path), backend="cpu")
    gpu = mdgpu.Simulation.from_lammps(str(path), backend="cuda")
    assert cpu.box.lengths[2] < 2.3  # shorter than the list cutoff
    assert gpu.backend.regrids == 0 and gpu.backend.grid_changes >= 1
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-10)
