"""Cell list by counting sort (count per cell, exclusive prefix sum, scatter).

The box is cut into ``nc`` cells per dimension of side L/nc >= half the list cutoff, plus a
margin of ``M`` cells on each side for ghosts. A local atom's cell comes from its position;
a ghost's cell is its owner's cell shifted by img * nc, in integers, so the grid maps onto
itself exactly under a periodic shift. That exactness is what lets the neighbour build scan
only half of the stencil. Outputs: ``cell_start`` (ncells + 1), ``cell_atoms`` (atoms in
cell order, ascending within a cell), per-atom flat cell index ``cell_of``. A dilute system
(use_sparse) is sorted by row_sort instead, into the same cell order without a pass over
the grid, and indexed by grid row (y, z) rather than by cell (neighbors._scan_rows).
"""
import math

import numpy as np
from numba import njit, prange
from numba.extending import register_jitable

from ...errors import MdgpuError

SAFETY = 1.0 + 1e-9


class Grid:
    """Cell grid for box lengths L and list cutoff ``cut`` (distance units)."""

    # LAMMPS refuses more neighbour bins than a 32-bit int counts ("Domain too large for neighbor bins").
    MAX_CELLS = 2**31 - 1

    def __init__(self, lo, L, cut, bins_per_cutoff=2):
        """``cut``: the list cutoff, or per dimension the cutoff's reach in the binned
        coordinates (a triclinic box is binned in fractional coordinates, lo 0 and L 1)."""
        self.lo = np.asarray(lo, dtype=np.float64)
        cuts = np.broadcast_to(np.asarray(cut, dtype=np.float64), (3,))
        nc = np.maximum(1.0, np.floor(L / (cuts * SAFETY / bins_per_cutoff)))
        if not float(np.prod(nc + 2.0 * (bins_per_cutoff + 1))) <= self.MAX_CELLS:  # also catches nan
            raise MdgpuError(f"domain too large for neighbor bins: the box ({' x '.join(f'{v:.6g}' for v in L)}) is too "
                             f"large for the neighbour cutoff {float(np.max(cuts)):.6g}")
        self.nc = nc.astype(np.int64)
        self.size = L / self.nc
        self.reach = np.array([math.ceil(c * SAFETY / s) for c, s in zip(cuts, self.size)], dtype=np.int64)
        self.margin = self.reach + 1
        self.dims = self.nc + 2 * self.margin
        self.ncells = int(np.prod(self.dims))

    def half_stencil_rows(self):
        """Rows (dz, dy) lexicographically after (0, 0) within ``reach``, as flat offsets of
        their first and last cell (dx = -reach .. +reach): cells of a row are adjacent in
        the flat order. The own row (dz = dy = 0, dx > 0) is handled by the caller."""
        rx, ry, rz = (int(r) for r in self.reach)
        nx, ny = int(self.dims[0]), int(self.dims[1])
        lo, hi = [], []
        for dz in range(0, rz + 1):
            for dy in range(-ry, ry + 1):
                if (dz, dy) > (0, 0):
                    lo.append((dz * ny + dy) * nx - rx)
                    hi.append((dz * ny + dy) * nx + rx)
        return np.array(lo, dtype=np.int64), np.array(hi, dtype=np.int64)


@njit(parallel=True, cache=True)
def assign_cells(x, src, img, lo, size, nc, margin, dims, cell_of):
    """Flat cell per atom: locals from position, ghosts from owner cell + img * nc."""
    n = x.shape[0]
    nx = dims[0]
    ny = dims[1]
    for i in prange(n):
        flat = 0
        for d in range(2, -1, -1):
            k = int(np.floor((x[i, d] - lo[d]) / size[d]))
            k = min(max(k, 0), nc[d] - 1)
            flat = flat * dims[d] + k + margin[d]
        cell_of[i] = flat
    ncz = dims[2]
    for g in prange(src.shape[0]):
        c = cell_of[src[g]]
        cx = c % nx + img[g, 0] * nc[0]
        cy = (c // nx) % ny + img[g, 1] * nc[1]
        cz = c // (nx * ny) + img[g, 2] * nc[2]
        if cx < 0 or cy < 0 or cz < 0 or cx >= nx or cy >= ny or cz >= ncz:
            cell_of[n + g] = -1  # beyond the margin: farther than the cutoff from every local
        else:
            cell_of[n + g] = (cz * ny + cy) * nx + cx


@njit(cache=True)
def counting_sort(cell_of, ncells, counts, fill, cell_atoms):
    """Counting sort into caller-owned buffers: counts (>= ncells + 1) int64, fill (>= ncells)
    int64, cell_atoms (>= len(cell_of)) int32; returns (cell_start, cell_atoms) views. The
    buffers are kept across builds: a dilute gas has ~80 cells per atom, and fresh arrays of
    that size cost more in page faults than the sort itself (2.8 -> 0.6 ms at 4096 atoms)."""
    n = cell_of.shape[0]
    counts = counts[:ncells + 1]
    counts[:] = 0
    for a in range(n):
        if cell_of[a] >= 0:
            counts[cell_of[a] + 1] += 1
    for c in range(ncells):
        counts[c + 1] += counts[c]
    fill = fill[:ncells]
    fill[:] = counts[:ncells]
    cell_atoms = cell_atoms[:counts[ncells]]
    for a in range(n):
        c = cell_of[a]
        if c >= 0:
            cell_atoms[fill[c]] = a
            fill[c] += 1
    return counts, cell_atoms


# Sparse index (a dilute system): more than this many grid cells per atom (ghosts included)
# and the dense counting sort's three passes over the grid (zero, prefix, copy: 0.6 ms per
# build for the 4096-atom gas's 328509 cells) cost more than the whole rest of a build.
# Below it the dense cell_start is kept: one lookup per stencil row beats a search in a row.
SPARSE_RATIO = 8
ROW_ATOMS = 4


def use_sparse(ncells, m, nx):
    """True where the build indexes rows of cells (row_sort) instead of every cell (``m``
    atoms with ghosts, ``nx`` cells per row): many cells per atom, and few atoms per row
    (at most ROW_ATOMS on average: the sparse scan filters every atom of the stencil's
    rows); the dense fill buffer (ncells) must hold row_sort's scratch."""
    return ncells > SPARSE_RATIO * max(m, 1) and m * nx <= ROW_ATOMS * ncells and ncells >= 2 * m + nx + 1


register_jitable(use_sparse)


@njit(cache=True)
def row_sort(cell_of, nx, nrows, row_start, scratch, cell_atoms):
    """The counting sort's cell order without touching every cell: a stable two-pass radix
    sort on the flat cell key, first by the cell's x index (nx bins), then by its row
    (y, z: nrows bins), so atoms end in ascending key and, within a cell, ascending index
    (the dense sort's order, bit for bit). Work O(atoms + nx + nrows), not O(cells).
    Buffers: row_start (>= nrows + 1) int64 gets each row's first sorted position;
    scratch (>= 2 * len(cell_of) + nx + 1) int64: the sorted atoms' x cells (key % nx)
    come back as its first part; cell_atoms (>= len(cell_of)) int32. Returns (row_start,
    x cells, cell_atoms) views;
    atoms with cell -1 (beyond the margin) are left out, as the dense sort leaves them."""
    # One integer division per atom (the row of its cell), packed with the x cell or the
    # atom into int64 scratch: the passes after it only shift and mask.
    n = cell_of.shape[0]
    key = scratch[:n]
    tmp = scratch[n:2 * n]
    xcount = scratch[2 * n:2 * n + nx + 1]
    xcount[:] = 0
    rs = row_start[:nrows + 1]
    rs[:] = 0
    m = 0
    for a in range(n):  # counts by x index and by row, and each atom's (row, x index)
        c = cell_of[a]
        if c >= 0:
            r = c // nx
            xc = c - r * nx
            key[a] = (r << 32) | xc
            xcount[xc + 1] += 1
            rs[r + 1] += 1
            m += 1
    for x in range(nx):
        xcount[x + 1] += xcount[x]
    for r in range(nrows):
        rs[r + 1] += rs[r]
    for a in range(n):  # pass 1: atoms (ascending index) by x index, into tmp as (row, atom)
        if cell_of[a] >= 0:
            kk = key[a]
            xc = kk & 0xFFFFFFFF
            tmp[xcount[xc]] = (kk >> 32 << 32) | a
            xcount[xc] += 1
    kx = scratch[:m]  # over key: not read after pass 1
    out = cell_atoms[:m]
    for k in range(m):  # pass 2, stable: by row; rs[r] runs to the row's end
        t = tmp[k]
        a = t & 0xFFFFFFFF
        r = t >> 32
        out[rs[r]] = a
        kx[rs[r]] = cell_of[a] - r * nx
        rs[r] += 1
    for r in range(nrows, 0, -1):  # back to each row's start
        rs[r] = rs[r - 1]
    rs[0] = 0
    return rs, kx, out


def sort_cells(cell_of, grid, bufs, sparse=None):
    """The build's cell sort into ``bufs`` (CPUBackend.bufs): (start, cell_atoms, keys) with
    keys None and start the dense cell_start, or (sparse, use_sparse) start the row start
    of row_sort and keys its sorted atoms' x cells. The dense buffers are sized for the grid in
    both cases (the compiled segments' build takes either branch from the same buffers);
    in the sparse case only their first atoms-sized part is touched. ``sparse`` True/False
    overrides the rule (tests: both indexes on one system; True needs the scratch room)."""
    m = len(cell_of)
    counts = bufs.get("cell_count", (grid.ncells + 1,), np.int64)
    fill = bufs.get("cell_fill", (grid.ncells,), np.int64)
    cell_atoms = bufs.get("cell_atoms", (m,), np.int32)
    if sparse is None:
        sparse = use_sparse(grid.ncells, m, int(grid.dims[0]))
    elif sparse and grid.ncells < 2 * m + int(grid.dims[0]) + 1:
        fill = np.empty(2 * m + int(grid.dims[0]) + 1, dtype=np.int64)
    if sparse:
        start, keys, atoms = row_sort(cell_of, int(grid.dims[0]), int(grid.dims[1] * grid.dims[2]), counts, fill,
                                      cell_atoms)
        return start, atoms, keys
    start, atoms = counting_sort(cell_of, grid.ncells, counts, fill, cell_atoms)
    return start, atoms, None
