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


@njit(parallel=True, cache=True)
def _scan(xs, ts, os_, cell_atoms, cell_start, rank, cell_of, nlocal, row_lo, row_hi, reach_x, cutneighsq,
          stride, nbr, nbro, count):
    for i in prange(nlocal):
        c = cell_of[i]
        k0 = rank[i]
        xi = xs[k0, 0]
        yi = xs[k0, 1]
        zi = xs[k0, 2]
        ti = ts[k0]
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
                dx = xi - xs[k, 0]
                dy = yi - xs[k, 1]
                dz = zi - xs[k, 2]
                if dx * dx + dy * dy + dz * dz <= cutneighsq[ti, ts[k]]:
                    if n < stride:
                        nbr[base + n] = cell_atoms[k]
                        nbro[base + n] = os_[k]
                    n += 1
        count[i] = n


@njit(parallel=True, cache=True)
def _scan_rows(xs, ts, os_, keys, cell_atoms, row_start, rank, cell_of, nlocal, row_lo, row_hi, reach_x, nx,
               cutneighsq, stride, nbr, nbro, count):
    """_scan on the sparse index (cells.row_sort): a stencil row's cells are found in its
    grid row's run of the sorted keys, from the row's start while the key is below the
    row's first cell, until it passes the last. Same candidates in the same order as the
    dense lookup (the keys ascend), so the same list; the cost is the atoms of the grid
    rows the stencil touches, not its cells (a dilute gas: about one atom per row)."""
    for i in prange(nlocal):
        c = cell_of[i]
        k0 = rank[i]
        xi = xs[k0, 0]
        yi = xs[k0, 1]
        zi = xs[k0, 2]
        ti = ts[k0]
        n = 0
        base = i * stride
        for r in range(-1, row_lo.shape[0]):
            if r < 0:
                first = c
                last = c + reach_x
                k = k0 + 1
                k_stop = row_start[c // nx + 1]
            else:
                first = c + row_lo[r]
                last = c + row_hi[r]
                row = (first + reach_x) // nx  # first + reach_x: the cell above c, same x
                k = row_start[row]
                k_stop = row_start[row + 1]
                while k < k_stop and keys[k] < first:
                    k += 1
            while k < k_stop and keys[k] <= last:
                dx = xi - xs[k, 0]
                dy = yi - xs[k, 1]
                dz = zi - xs[k, 2]
                if dx * dx + dy * dy + dz * dz <= cutneighsq[ti, ts[k]]:
                    if n < stride:
                        nbr[base + n] = cell_atoms[k]
                        nbro[base + n] = os_[k]
                    n += 1
                k += 1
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
    ``keys`` given (the sorted cell keys of cells.row_sort): ``cell_start`` is its row start
    and the sparse scan runs; the list is the same either way."""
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
            _scan_rows(xs, ts, os_, keys, cell_atoms, cell_start, rank, cell_of, nlocal, row_lo, row_hi,
                       int(grid.reach[0]), int(grid.dims[0]), cutneighsq, stride, nbr, nbro, count)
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
