"""cuda backend under the CUDA simulator (run by test_cuda_simulator.py): a barostat that
shrinks a dilute box by a third, far past the 13% the cell grid made at set-up allows, is
re-gridded by the host at its syncs (thermo steps) and matches the cpu backend; a shrink
between two syncs past what the grid's image codes hold (its one cell along z) is refused."""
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
    assert shrink[0] < 0.75, shrink  # far past the 1/1.15 the first grid allows
    assert gpu.backend.regrids >= 1
    assert tuple(gpu.backend.grid.nc) != (3, 2, 1)
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-10)


def test_too_fast_a_shrink_between_syncs_is_refused(tmp_path):
    """The re-grid happens at host syncs only (no per-step read-back); between them the device
    widens the stencil, but z's single cell would need a second image shift: the run stops."""
    path = tmp_path / "in.gas"
    path.write_text(GAS.replace("thermo 2", "thermo 20"))
    with pytest.raises(mdgpu.MdgpuError) as err:
        mdgpu.Simulation.from_lammps(str(path), backend="cuda")
    assert str(err.value).endswith("the box shrank by more than the cell grid's image shifts allow between two "
                                   "host syncs: print thermo more often or split the run")

