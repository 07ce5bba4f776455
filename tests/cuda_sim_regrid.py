"""cuda backend under the CUDA simulator (collected by test_cuda_simulator.py with
NUMBA_ENABLE_CUDASIM=1): the cell grid of a barostatted box is remade on the device at every
list build (backends/cuda/regrid.py), with no host sync between the run's first and last
step. An npt box that shrinks by about 40% and one that grows by about 50% in 20 steps,
orthogonal and triclinic (32 atoms, a short cutoff so that the box spans several cells):
thermo rows, positions and image flags equal the cpu backend's, the grid after the run is not
the one of the first build, and the backend's counters say the device changed it
(``grid_changes``) with no host re-grid (``regrids``). Also: the same in single and mixed
precision (against the cpu backend's same mode), the cells force path (no list: the stencil
reach follows the box between builds), a growth past the cell arrays' capacity (the
device keeps the capped grid, the host enlarges the arrays at its next sync), and the one
refusal left: a box shrunk far below the cutoff between two syncs."""
import os

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402
from mdgpu.backends.cuda import backend as cuda_backend  # noqa: E402

SETUP = """
units lj
boundary {boundary}
lattice fcc {rho}
region box {region}
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create {temp} 4928 loop geom
pair_style lj/cut {cut}
pair_coeff 1 1 1.0 1.0 {cut}
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
fix 1 all npt temp {temp} {temp} 0.1 {press} {p} {p} {pdamp}{press2}
thermo_style custom step temp pe press vol lx ly lz xy xz yz ecouple econserve
thermo 20
"""
CUBE = "block 0 2 0 2 0 2"
PRISM = "prism 0 2 0 2 0 2 0.2 -0.1 0.1"
# a dilute gas at P* 3 shrinks to ~0.58 of its lengths (3 cells a side of the 1.8 list
# cutoff to 2); a hot dense liquid at P* 0 grows to ~1.5 times them (2 cells to 3)
SHRINK = dict(rho=0.1, temp=2.0, cut=1.5, p=3.0, pdamp=0.05, boundary="p p p", press2="")
GROW = dict(rho=0.8442, temp=5.0, cut=1.2, p=0.0, pdamp=0.05, boundary="p p p", press2="")
CASES = {
    "shrink_ortho": dict(SHRINK, region=CUBE, press="iso"),
    "shrink_tri": dict(SHRINK, region=PRISM, press="tri"),
    "grow_ortho": dict(GROW, region=CUBE, press="iso"),
    "grow_tri": dict(GROW, region=PRISM, press="tri", pdamp=0.07),
    # x and y barostatted, z shrink-wrapped: its cells are re-gridded over the wrapped extent
    "shrink_xy_wrap_z": dict(SHRINK, region=CUBE, boundary="p p s", press="x", press2=" y 3.0 3.0 0.05"),
}
STEPS = 20


def run(case, backend, precision="double", force_path="list"):
    """The case's 20 steps with thermo (the only host syncs) at steps 0 and 20; returns the
    simulation and the host's grid mirror after the first build (cells per side)."""
    sim = mdgpu.Simulation.from_string(SETUP.format(**case), backend=backend, precision=precision)
    if backend == "cuda":
        sim.backend.force_path = force_path  # (before the run's attach allocates the list)
    first = []

    def cb(s):
        if not first and backend == "cuda":
            first.append(tuple(s.backend.grid.nc))
    sim.run(STEPS, every=STEPS, callback=cb)
    sim.close()
    return sim, (first[0] if first else None)


def lengths(sim):
    return np.array([sim.thermo[k] for k in ("Lx", "Ly", "Lz")])


@pytest.mark.parametrize("name", sorted(CASES))
def test_device_regrid_equals_cpu(name):
    cpu, _ = run(CASES[name], "cpu")
    gpu, nc0 = run(CASES[name], "cuda")
    ratio = lengths(cpu)[:, -1] / lengths(cpu)[:, 0]
    if name == "shrink_xy_wrap_z":
        ratio = ratio[:2]
    if name.startswith("shrink"):
        assert ratio.mean() < 0.62, ratio
    else:
        assert ratio.mean() > 1.45, ratio
    assert set(gpu.thermo) == set(cpu.thermo)
    assert len(cpu.thermo["Step"]) == 2  # no host sync between the first and the last step
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-10)
    np.testing.assert_array_equal(gpu.state.image[np.argsort(gpu.state.ids)],
                                  cpu.state.image[np.argsort(cpu.state.ids)])
    be = gpu.backend
    assert be.regrids == 0 and be.grid_changes >= 1, (be.regrids, be.grid_changes)
    assert tuple(be.grid.nc) != nc0, (nc0, be.grid.nc)
    nc = np.array(be.grid.nc)
    assert (nc < nc0).any() if name.startswith("shrink") else (nc > nc0).any(), (nc0, nc)


def test_cells_force_path_between_device_regrids():
    """force_path cells (no list): each evaluation walks the stencil of the last build's cells,
    its reach widened on the device as the box shrinks (stencil_reach); the builds re-grid."""
    cpu, _ = run(CASES["shrink_tri"], "cpu")
    gpu, nc0 = run(CASES["shrink_tri"], "cuda", force_path="cells")
    assert gpu.backend.nbr is None
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-10)
    assert gpu.backend.regrids == 0 and gpu.backend.grid_changes >= 1 and tuple(gpu.backend.grid.nc) != nc0


@pytest.mark.parametrize("name,precision", [("shrink_ortho", "single"), ("grow_tri", "mixed")])
def test_device_regrid_in_float32_modes(name, precision):
    """The re-grid reads the float32 box (single) or the float64 box with float32 pairs (mixed):
    the rows equal the cpu backend's run in the same mode."""
    cpu, _ = run(CASES[name], "cpu", precision)
    gpu, nc0 = run(CASES[name], "cuda", precision)
    tol = 1e-5 if precision == "single" else 1e-6
    for key in ("Temp", "PotEng", "Volume", "Lx", "Ly", "Lz"):
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=tol, err_msg=key)
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-4)
    assert gpu.backend.regrids == 0 and gpu.backend.grid_changes >= 1
    assert tuple(gpu.backend.grid.nc) != nc0


def test_growth_past_the_capacity_keeps_coarse_cells_until_the_sync(monkeypatch):
    """Cell arrays made for a growth by 1.1 only: the device caps the cells per side there
    (bigger cells: the same pairs), flags it, and the host enlarges the arrays at the next
    sync; the rows still equal the cpu backend's."""
    monkeypatch.setattr(cuda_backend, "CAP_GROW", 1.1)
    case = CASES["grow_ortho"]
    cpu, _ = run(case, "cpu")
    gpu, nc0 = run(case, "cuda")
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-10)
    be = gpu.backend
    assert be.regrids == 1  # the capacity, at the last sync
    assert (np.array(be.cap) > np.array(nc0)).all() and be.cells.ncells == int(np.prod(be.cap))
    assert (np.array(be.grid.nc) > np.array(nc0)).any()


def test_a_box_far_below_the_cutoff_between_syncs_is_refused():
    """z dilated to a fifth (1.37, below the 1.8 list cutoff) behind the host's back: a cell
    stencil of two images along z needs image codes the list entries were not made with."""
    sim = mdgpu.Simulation.from_string(SETUP.format(**CASES["shrink_ortho"]) + "run 0\n", backend="cuda")
    be, st = sim.backend, sim.state
    assert be.grid.smax == 1
    sc = be.scalars([1.0, 1.0, 0.2, *st.box.lo, *np.zeros(6)])
    be.box_dilate(st, 1, sc, 0, (False, False, True))
    be.build_neighbors(st)
    with pytest.raises(mdgpu.MdgpuError) as err:
        be.sync_control(st)
    assert str(err.value) == ("the box shrank by more than the cell grid's image shifts allow between two host "
                              "syncs: print thermo more often or split the run")
