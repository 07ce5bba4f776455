"""Full neighbour list from the cell arrays (issue item 7): 27-cell stencil, Newton off.

One thread per atom i walks the (2 reach + 1)^3 stencil cells (27 unless the box is shorter
than the cutoff) and keeps every (j, image) with |x_i - x_j - shift|^2 <= cutneigh^2, the
pair (i, j) appearing in both atoms' rows; forces then need no atomics and no reaction
writes. Entry k of row i is ``nbr[k, i] = (j << bits) | image_code`` (``grid.py``), so a
warp's threads read consecutive words. A row that would exceed ``stride`` is still counted
(``count[i]`` holds the true length), its surplus is not written, and the largest such count
goes to ``ctl[NEED]``: the host grows the list from that number, and until then the force
kernel computes such rows straight from the cells, so no pair is ever lost.
Layout: x (3, N) storage dtype; types, cell_of, cell_start, cell_atoms, count int32;
shifts (3, ncodes) storage dtype; cutneighsq (T+1, T+1) storage dtype; sizes and the grid in the
int64 geometry record ``geom`` (records.py). Distances in the
storage precision (float64 in double and mixed).
"""
from numba import cuda

from . import records as R
from .control import NEED
from .stencil import decompose, stencil_axis


def build_full_list(ctl, gate, x, types, cell_of, geom, cell_start, cell_atoms, shifts, cutneighsq, nbr, count):
    if ctl[gate] == 0:
        return
    i = cuda.grid(1)
    n = geom[R.N]
    if i >= n:
        return
    stride = geom[R.STRIDE]
    bits = geom[R.BITS]
    ncx = geom[R.NCX]
    ncy = geom[R.NCY]
    ncz = geom[R.NCZ]
    rx = geom[R.RX]
    ry = geom[R.RY]
    rz = geom[R.RZ]
    px = geom[R.PX]
    py = geom[R.PY]
    pz = geom[R.PZ]
    smax = geom[R.SMAX]
    cx, cy, cz = decompose(cell_of[i], ncx, ncy)
    xi = x[0, i]
    yi = x[1, i]
    zi = x[2, i]
    ti = types[i]
    B = 2 * smax + 1
    self_code = smax * (1 + B + B * B)
    m = 0
    for oz in range(-rz, rz + 1):
        wz, sz, okz = stencil_axis(cz, oz, ncz, pz)
        if not okz:
            continue
        for oy in range(-ry, ry + 1):
            wy, sy, oky = stencil_axis(cy, oy, ncy, py)
            if not oky:
                continue
            for ox in range(-rx, rx + 1):
                wx, sx, okx = stencil_axis(cx, ox, ncx, px)
                if not okx:
                    continue
                code = (sx + smax) + B * ((sy + smax) + B * (sz + smax))
                w = (wz * ncy + wy) * ncx + wx
                shx = shifts[0, code]
                shy = shifts[1, code]
                shz = shifts[2, code]
                for k in range(cell_start[w], cell_start[w + 1]):
                    j = cell_atoms[k]
                    if j == i and code == self_code:
                        continue
                    dx = xi - (x[0, j] + shx)
                    dy = yi - (x[1, j] + shy)
                    dz = zi - (x[2, j] + shz)
                    if dx * dx + dy * dy + dz * dz <= cutneighsq[ti, types[j]]:
                        if m < stride:
                            nbr[m, i] = (j << bits) | code
                        m += 1
    count[i] = m
    if m > stride:
        cuda.atomic.max(ctl, NEED, m)


def closest_pair(x, types, cell_of, geom, cell_start, cell_atoms, shifts, cutneighsq, best_rsq, best_j):
    """Per atom, the nearest other atom (or image) within the list cutoff; -1 when none."""
    i = cuda.grid(1)
    n = geom[R.N]
    if i >= n:
        return
    ncx = geom[R.NCX]
    ncy = geom[R.NCY]
    ncz = geom[R.NCZ]
    rx = geom[R.RX]
    ry = geom[R.RY]
    rz = geom[R.RZ]
    px = geom[R.PX]
    py = geom[R.PY]
    pz = geom[R.PZ]
    smax = geom[R.SMAX]
    cx, cy, cz = decompose(cell_of[i], ncx, ncy)
    B = 2 * smax + 1
    self_code = smax * (1 + B + B * B)
    best = x[0, i] - x[0, i]  # a zero of the storage dtype (a literal would be float64)
    bj = -1
    for oz in range(-rz, rz + 1):
        wz, sz, okz = stencil_axis(cz, oz, ncz, pz)
        if not okz:
            continue
        for oy in range(-ry, ry + 1):
            wy, sy, oky = stencil_axis(cy, oy, ncy, py)
            if not oky:
                continue
            for ox in range(-rx, rx + 1):
                wx, sx, okx = stencil_axis(cx, ox, ncx, px)
                if not okx:
                    continue
                code = (sx + smax) + B * ((sy + smax) + B * (sz + smax))
                w = (wz * ncy + wy) * ncx + wx
                for k in range(cell_start[w], cell_start[w + 1]):
                    j = cell_atoms[k]
                    if j == i and code == self_code:
                        continue
                    dx = x[0, i] - (x[0, j] + shifts[0, code])
                    dy = x[1, i] - (x[1, j] + shifts[1, code])
                    dz = x[2, i] - (x[2, j] + shifts[2, code])
                    rsq = dx * dx + dy * dy + dz * dz
                    if rsq <= cutneighsq[types[i], types[j]] and (bj < 0 or rsq < best):
                        best = rsq
                        bj = j
    best_rsq[i] = best
    best_j[i] = bj
