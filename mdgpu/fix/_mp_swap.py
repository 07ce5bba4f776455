"""What fix thermal/conductivity and fix viscosity (Muller-Plathe swaps) share: the two slabs
along one box direction and the ranked pick of swap candidates, both as LAMMPS forms them.

The swaps act on a handful of atoms every N steps, so they run on the host: the fix syncs
the state to the host (a no-op on the reference and cpu backends; a full copy on cuda),
changes the picked velocities and uploads the state again. N is typically 10-1000 steps.
"""
from __future__ import annotations

import numpy as np
from numba import njit

#: LAMMPS's BIG: a slot with no candidate (and, for fix viscosity's default vtarget, the target).
BIG = 1.0e10


def slab_bounds(box, dim, nbin):
    """(lo_lo, lo_hi, hi_lo, hi_hi): the bottom bin and the bin just above half height, in box
    units, with LAMMPS's arithmetic (binsize = L / nbin, offsets (nbin/2) binsize)."""
    lo, hi = float(box.lo[dim]), float(box.hi[dim])
    binsize = (hi - lo) / nbin
    half = nbin // 2
    return lo, lo + binsize, lo + half * binsize, lo + (half + 1) * binsize


def slab_coordinate(state, dim):
    """Coordinate ``dim`` of every atom, mapped once into a periodic box (LAMMPS maps an atom
    that left the box since the last reneighbouring back by one period)."""
    box = state.box
    c = state.x[:, dim].copy()
    if box.periodic[dim]:
        lo, hi = float(box.lo[dim]), float(box.hi[dim])
        prd = hi - lo
        below, above = c < lo, c >= hi
        c[below] += prd
        c[above & ~below] -= prd
    return c


@njit(cache=True)
def pick_smallest(keys, candidate, nswap, index, value):
    """Up to ``nswap`` candidates with the smallest keys, ranked, into index/value (length
    nswap + 1); returns how many. LAMMPS's insertion in storage order: a key enters a full
    list only if strictly below its last entry, and goes before entries equal to it."""
    n = 0
    for i in range(keys.shape[0]):
        if not candidate[i]:
            continue
        k = keys[i]
        if n < nswap or k < value[nswap - 1]:
            ins = n - 1
            while ins >= 0:
                if k > value[ins]:
                    break
                ins -= 1
            ins += 1
            for m in range(n - 1, ins - 1, -1):
                value[m + 1] = value[m]
                index[m + 1] = index[m]
            value[ins] = k
            index[ins] = i
            if n < nswap:
                n += 1
    return n


def ranked(keys, candidate, nswap):
    """(storage indices, keys) of the ranked pick (see :func:`pick_smallest`)."""
    index = np.zeros(nswap + 1, dtype=np.int64)
    value = np.zeros(nswap + 1, dtype=np.float64)
    n = pick_smallest(np.ascontiguousarray(keys, dtype=np.float64), np.ascontiguousarray(candidate),
                      int(nswap), index, value)
    return index[:n], value[:n]
