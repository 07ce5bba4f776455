"""cuda backend under the CUDA simulator: fix box/relax with minimize ends at the cpu backend's
box and energy after the same iterations (run by test_cuda_simulator.py with
NUMBA_ENABLE_CUDASIM=1): an orthogonal box relaxed aniso, and a prism relaxed tri (its tilts
change through the device's triclinic box set). Tiny: 31 atoms, at most 12 iterations."""
import os

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402

CRYSTAL = """
units lj
lattice fcc 0.95
region box block 0 2 0 2 0 2
create_box 1 box
create_atoms 1 box
mass 1 1.0
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
group gone id 5
delete_atoms group gone
thermo_style custom step pe press vol lx ly lz
thermo 3
fix br all box/relax aniso 0.5 vmax 0.002
minimize 1e-12 0 12 200
"""


def test_cuda_box_relax_equals_cpu(tmp_path):
    path = tmp_path / "in.relax"
    path.write_text(CRYSTAL)
    cpu, gpu = (mdgpu.Simulation.from_lammps(str(path), backend=b) for b in ("cpu", "cuda"))
    assert gpu.step == cpu.step > 5
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-9, atol=1e-10, err_msg=key)
    assert abs(cpu.state.box.lengths[0] - 2 * (4 / 0.95) ** (1 / 3)) > 1e-3  # the box relaxed
    np.testing.assert_allclose(gpu.state.box.lo, cpu.state.box.lo, rtol=0, atol=1e-10)
    np.testing.assert_allclose(gpu.state.box.hi, cpu.state.box.hi, rtol=0, atol=1e-10)
    print("cuda box/relax matches cpu")


PRISM = CRYSTAL.replace("region box block 0 2 0 2 0 2", "region box prism 0 2 0 2 0 2 0.3 0.2 0.1").replace(
    "vol lx ly lz", "vol lx ly lz xy xz yz").replace("box/relax aniso 0.5 vmax 0.002", "box/relax tri 0.0 vmax 0.002")


def test_cuda_box_relax_tri_equals_cpu(tmp_path):
    path = tmp_path / "in.relax_tri"
    path.write_text(PRISM)
    cpu, gpu = (mdgpu.Simulation.from_lammps(str(path), backend=b) for b in ("cpu", "cuda"))
    assert gpu.state.box.triclinic and cpu.state.box.triclinic
    assert gpu.step == cpu.step > 5
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-9, atol=1e-10, err_msg=key)
    tilts = [np.array([s.state.box.xy, s.state.box.xz, s.state.box.yz]) for s in (cpu, gpu)]
    lattice = (4 / 0.95) ** (1 / 3)  # the prism tilts are in lattice units
    assert np.max(np.abs(tilts[0] - np.array([0.3, 0.2, 0.1]) * lattice)) > 1e-4  # the tilts relaxed
    np.testing.assert_allclose(tilts[1], tilts[0], rtol=0, atol=1e-10)
    np.testing.assert_allclose(gpu.state.box.lo, cpu.state.box.lo, rtol=0, atol=1e-10)
    np.testing.assert_allclose(gpu.state.box.hi, cpu.state.box.hi, rtol=0, atol=1e-10)
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-10)
    print("cuda box/relax tri matches cpu")
