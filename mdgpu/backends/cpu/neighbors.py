"""Half neighbour list from the cell grid: each pair once (Newton's third law in the force).

Local i scans its own cell for atoms stored after it, and the half of the stencil that is
lexicographically after its cell. A periodic pair appears as (i, image of j) and (j, image
of i) with opposite cell offsets, and only one offset is in the half stencil, so each pair
is kept exactly once. Layout: padded rows, ``nbr[i * stride + k]`` for k < ``count[i]``,
int32 indices into the local+ghost arrays; a row that overflows is counted, not written,
and the caller rebuilds with a larger stride, so no pair is ever dropped.
"""
import numpy as np
from numba import njit, prange
from numba.extending import register_jitable


@register_jitable(inline="always")
def _own(i, cell_of, rank, xs, ts):
    """Local atom i's cell, sorted position, position and type, as both scans start a row."""
    k0 = rank[i]
    return cell_of[i], k0, xs[k0, 0], xs[k0, 1], xs[k0, 2], ts[k0]


@register_jitable(inline="always")
def _keep(k, xi, yi, zi, ti, xs, ts, os_, cell_atoms, cutneighsq, base, n, stride, nbr, nbro):
    """The pair test of both scans: sorted atom k within the type pair's neighbour cutoff of
    atom i (at xi yi zi, type ti) is entry n of i's row (written while the row has room,
    counted either way); returns the row's new count. A plain function inlined into the
    jitted scans (numba's cache keeps a module-level helper by reference)."""
    dx = xi - xs[k, 0]
    dy = yi - xs[k, 1]
    dz = zi - xs[k, 2]
    if dx * dx + dy * dy + dz * dz <= cutneighsq[ti, ts[k]]:
        if n < stride:
            nbr[base + n] = cell_atoms[k]
            nbro[base + n] = os_[k]
        n += 1
    return n


@njit(parallel=True, cache=True)
def _scan(xs, ts, os_, cell_atoms, cell_start, rank, cell_of, nlocal, row_lo, row_hi, reach_x, cutneighsq,
          stride, nbr, nbro, count):
    for i in prange(nlocal):
        c, k0, xi, yi, zi, ti = _own(i, cell_of, rank, xs, ts)
        n = 0
        base = i * stride
        # Own row: the rest of the own cell, then the reach_x cells after it - one
        # contiguous run of the cell-sorted arrays. Other rows: (2 reach_x + 1) cells each,
        # contiguous too, so every row is a single loop.
        for r in range(-1, row_lo.shape[0]):
            if r < 0:
                k_begin = k0 + 1
                k_end = cell_start[c + reach_x + 1]
            else:
                k_begin = cell_start[c + row_lo[r]]
                k_end = cell_start[c + row_hi[r] + 1]
            for k in range(k_begin, k_end):
                n = _keep(k, xi, yi, zi, ti, xs, ts, os_, cell_atoms, cutneighsq, base, n, stride, nbr, nbro)
        count[i] = n


@njit(parallel=True, cache=True)
def _scan_rows(xs, ts, os_, kx, cell_atoms, row_start, rank, cell_of, nlocal, row_lo, reach_x, nx, cutneighsq,
               stride, nbr, nbro, count):
    """_scan on the sparse index (cells.row_sort; ``kx`` each sorted atom's x cell). The
    stencil's rows are runs of consecutive grid rows (in 3-D: dz = 0 rows dy >= 0, then
    one run of 2 reach_y + 1 rows per dz > 0), and the sorted atoms of a run of rows are
    contiguous, in the dense scan's order (row, then cell, then index); a candidate is kept
    where its x cell is within reach_x of i's, as the dense rows' cells are. Same
    candidates in the same order, so the same list; per atom a few contiguous loops over
    the atoms of the stencil's rows, with no search and no pass over empty cells."""
    # runs of consecutive row offsets (relative to i's row; the own row, offset 0, first):
    # run j covers offsets run_a[j] .. run_b[j]
    nr = row_lo.shape[0]
    run_a = np.empty(nr + 1, dtype=np.int64)
    run_b = np.empty(nr + 1, dtype=np.int64)
    run_a[0] = 0
    run_b[0] = 0
    nrun = 1
    for r in range(nr):
        d = (row_lo[r] + reach_x) // nx
        if d == run_b[nrun - 1] + 1:
            run_b[nrun - 1] = d
        else:
            run_a[nrun] = d
            run_b[nrun] = d
            nrun += 1
    for i in prange(nlocal):
        c, k0, xi, yi, zi, ti = _own(i, cell_of, rank, xs, ts)
        crow = c // nx
        cx = c - crow * nx
        n = 0
        base = i * stride
        for j in range(nrun):
            # the own run starts after i: the rest of i's row has x cell >= cx (sorted)
            k_begin = k0 + 1 if j == 0 else row_start[crow + run_a[j]]
            k_end = row_start[crow + run_b[j] + 1]
            for k in range(k_begin, k_end):
                if abs(kx[k] - cx) > reach_x:
                    continue
                n = _keep(k, xi, yi, zi, ti, xs, ts, os_, cell_atoms, cutneighsq, base, n, stride, nbr, nbro)
        count[i] = n


@njit(parallel=True, cache=True)
def _gather(xall, types_all, owner, cell_atoms, xs, ts, os_, rank):
    for k in prange(cell_atoms.shape[0]):
        a = cell_atoms[k]
        xs[k, 0] = xall[a, 0]
        xs[k, 1] = xall[a, 1]
        xs[k, 2] = xall[a, 2]
        ts[k] = types_all[a]
        os_[k] = owner[a]
        rank[a] = k


def build_half_list(xall, types_all, owner, nlocal, grid, cell_of, cell_start, cell_atoms, cutneighsq, stride,
                    bufs, keys=None):
    """Returns (nbr, nbro, count, stride): neighbour indices into the local+ghost arrays and
    the same neighbours as owner (local) indices, where the force kernel adds the reaction.
    The stride grows until every row fits. ``bufs`` reuses arrays between builds.
    ``keys`` given (the sorted atoms' x cells of cells.row_sort): ``cell_start`` is its row
    start and the sparse scan runs; the list is the same either way."""
    xs = bufs.get("xs", (len(cell_atoms), 3), np.float64)
    ts = bufs.get("ts", (len(cell_atoms),), np.int32)
    os_ = bufs.get("os", (len(cell_atoms),), np.int32)
    rank = bufs.get("rank", (len(xall),), np.int64)
    rank[:] = -1
    _gather(xall, types_all, owner, cell_atoms, xs, ts, os_, rank)
    row_lo, row_hi = grid.half_stencil_rows()
    count = bufs.get("count", (nlocal,), np.int32)
    while True:
        nbr = bufs.get("nbr", (max(1, nlocal * stride),), np.int32)
        nbro = bufs.get("nbro", (max(1, nlocal * stride),), np.int32)
        if keys is None:
            _scan(xs, ts, os_, cell_atoms, cell_start, rank, cell_of, nlocal, row_lo, row_hi, int(grid.reach[0]),
                  cutneighsq, stride, nbr, nbro, count)
        else:
            _scan_rows(xs, ts, os_, keys, cell_atoms, cell_start, rank, cell_of, nlocal, row_lo, int(grid.reach[0]),
                       int(grid.dims[0]), cutneighsq, stride, nbr, nbro, count)
        need = int(count.max()) if nlocal else 0
        if need <= stride:
            return nbr, nbro, count, stride
        stride = need + 8


@njit(cache=True)
def closest_pair(xall, nbro, nbr, count, stride):
    """Smallest squared distance in the list and its atoms (owner indices); -1 when empty."""
    best = np.inf
    bi = -1
    bj = -1
    for i in range(count.shape[0]):
        for jj in range(i * stride, i * stride + count[i]):
            j = nbr[jj]
            dx = xall[i, 0] - xall[j, 0]
            dy = xall[i, 1] - xall[j, 1]
            dz = xall[i, 2] - xall[j, 2]
            rsq = dx * dx + dy * dy + dz * dz
            if rsq < best:
                best = rsq
                bi = i
                bj = nbro[jj]
    return best, bi, bj
