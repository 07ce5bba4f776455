"""The sparse cell index of the cpu backend (cells.row_sort, neighbors._scan_rows), used where
the grid has many more cells than atoms (a dilute gas): it must give the dense counting sort's
cell order and the dense scan's neighbour list element for element (the force sums in list
order, so the same list is the same bits), in every box the builds handle, and a dilute run
must give the same bits with and without the compiled segments (whose build takes the same
branch)."""
import numpy as np
import pytest

import mdgpu
from mdgpu.backends.cpu import cells, neighbors, segments


def test_row_sort_is_the_counting_sort():
    rng = np.random.default_rng(7)
    nx, ny, nz = 11, 7, 5
    ncells = nx * ny * nz
    for m in (0, 1, 40, 300):
        cell_of = rng.integers(-1, ncells, size=m).astype(np.int64)
        start, atoms = cells.counting_sort(cell_of, ncells, np.empty(ncells + 1, np.int64), np.empty(ncells, np.int64),
                                           np.empty(max(m, 1), np.int32))
        rs, keys, ratoms = cells.row_sort(cell_of, nx, ny * nz, np.empty(ny * nz + 1, np.int64),
                                          np.empty(2 * m + nx + 1, np.int64), np.empty(max(m, 1), np.int32))
        np.testing.assert_array_equal(ratoms, atoms)
        np.testing.assert_array_equal(keys, cell_of[atoms] % nx)  # the sorted atoms' x cells
        np.testing.assert_array_equal(rs, start[::nx])  # each row's first sorted position


def dense_and_sparse(sim):
    """The list of the current state built with each index on the same grid and ghosts."""
    be, st = sim.backend, sim.state
    be.build_neighbors(st)
    xb, lo, L, cut = be._binning(st)
    grid = cells.Grid(lo, L, cut)
    n, ng = st.natoms, len(be.src)
    cell_of = np.empty(n + ng, dtype=np.int64)
    cells.assign_cells(xb, be.src, be.img, lo, grid.size, grid.nc, grid.margin, grid.dims, cell_of)
    out = []
    for sparse in (False, True):
        bufs = type(be.bufs)()
        start, atoms, keys = cells.sort_cells(cell_of, grid, bufs, sparse=sparse)
        assert (keys is not None) == sparse
        nbr, nbro, count, stride = neighbors.build_half_list(be.xall, be.types_all, be.owner, n, grid, cell_of, start,
                                                             atoms, be.cutneighsq, 4, bufs, keys)
        out.append([(nbr[i * stride:i * stride + count[i]].tolist(), nbro[i * stride:i * stride + count[i]].tolist())
                    for i in range(n)])
    return out


GAS = """units lj
atom_style atomic
{dim}
{boundary}
region box {region}
create_box 2 box
create_atoms 1 random 300 4711 box
create_atoms 2 random 100 4712 box
mass * 1.0
pair_style lj/cut 3.0
pair_coeff * * 1.0 1.0
pair_coeff 1 2 1.0 1.0 2.0
neighbor 0.5 bin
"""


@pytest.mark.parametrize("dim,boundary,region", [
    ("", "", "block 0 40 0 40 0 40"),
    ("", "boundary p s f", "block 0 40 0 40 0 40"),
    ("", "", "prism 0 12 0 10 0 9 2 -1.5 1"),  # lattice atoms (create_atoms random: orthogonal boxes)
    ("dimension 2", "", "block 0 150 0 150 -0.5 0.5"),
    ("", "", "block 0 9 0 9 0 9"),  # dense: the sparse scan on a grid of few cells
])
def test_sparse_list_is_the_dense_list(dim, boundary, region):
    text = GAS.format(dim=dim, boundary=boundary, region=region)
    if "prism" in region:
        text = text.replace("create_atoms 1 random 300 4711 box", "lattice sc 0.03\ncreate_atoms 1 box") \
            .replace("create_atoms 2 random 100 4712 box", "group odd id 1:1000:3\nset group odd type 2\n"
                     "displace_atoms all random 0.4 0.4 0.4 4713 units box")
    if "block 0 9 " in region:  # dense random atoms overlap: the list is what is compared
        text = text.replace("random 300", "random 900")
    sim = mdgpu.Simulation.from_string(text + "run 0\n", backend="cpu")
    dense, sparse = dense_and_sparse(sim)
    assert sum(len(r[0]) for r in dense) > 50  # pairs to order
    assert sparse == dense


RUN = """units lj
atom_style atomic
lattice sc 0.02
region box block 0 8 0 8 0 8
create_box 1 box
create_atoms 1 box
displace_atoms all random 0.5 0.5 0.5 4715 units box
mass 1 1.0
velocity all create 1.5 87287 loop geom
pair_style lj/cut 3.0
pair_coeff 1 1 1.0 1.0
neighbor 0.5 bin
neigh_modify every 1 delay 0 check yes
fix 1 all nve
thermo 50
run 300
"""


def test_dilute_run_bitwise_with_and_without_segments(monkeypatch):
    sims = []
    for enabled in (False, True):
        monkeypatch.setattr(segments, "ENABLED", enabled)
        sims.append(mdgpu.Simulation.from_string(RUN, backend="cpu"))
    a, b = sims
    L = a.state.box.lengths
    g = cells.Grid(np.zeros(3), L, a.backend.cutneigh_max)
    assert cells.use_sparse(g.ncells, a.state.natoms + a.backend.ghost_count(), int(g.dims[0]))
    assert getattr(b.backend, "segment_builds", 0) > 5 and a.stats.builds > 5 and a.backend.neighbor_count() > 50
    for k in a.thermo:
        np.testing.assert_array_equal(a.thermo[k], b.thermo[k], err_msg=k)
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.forces, b.forces)
