"""Wrap atoms into the periodic box and give each its cell (issue item 1).

One thread per atom. Periodic dimensions: x -> x - floor((x - lo) / L) L with the image flag
changed by the same integer (the host State.wrap formula, so both round alike), then the
half-open interval [lo, hi) enforced against rounding. The cell index is
floor((x - lo) / size) clamped to [0, nc - 1] (clamping keeps atoms outside a non-periodic
face in the edge cell, which is safe: they are farther than a cell from the other cells).
Layout: x (3, N) storage dtype, image (3, N) int32, cell_of (N,) int32, flat cell
(cz * ncy + cy) * ncx + cx. The cells per side and the periodic flags come from the int64
geometry record ``geom`` (records.py), not from launch arguments: on a changing box the
device re-grids just before this kernel (regrid.py), so the host does not know them. Float
arithmetic in the storage precision.

fix deform remap v: an atom of group ``vbit`` (0: none) whose image changes takes the box's
streaming rate with it, v -= (image change) h_rate as State.wrap orders it (x, then y, then
z crossings); r0..r5 are LAMMPS's h_rate (the host box's, as storage-dtype launch arguments).
"""
import math

from numba import cuda

from . import records as R


@cuda.jit(device=True, inline=True)
def remap_velocity(v, i, e0, e1, e2, r0, r1, r2, r3, r4, r5):
    """v -= image change (e0 e1 e2) times the streaming rate, in State.wrap's order."""
    v0 = v[0, i]
    v1 = v[1, i]
    v2 = v[2, i]
    v0 -= e0 * r0
    v0 -= e1 * r5
    v1 -= e1 * r1
    v0 -= e2 * r4
    v1 -= e2 * r3
    v2 -= e2 * r2
    v[0, i] = v0
    v[1, i] = v1
    v[2, i] = v2


def make_wrap_and_index(prec):
    S = prec.store

    def wrap_and_index(ctl, gate, x, image, n, lo, hi, L, size, geom, cell_of, v, mask, vbit, r0, r1, r2, r3,
                       r4, r5):
        if ctl[gate] == 0:
            return
        i = cuda.grid(1)
        if i >= n:
            return
        e0 = image[0, i]
        e1 = image[1, i]
        e2 = image[2, i]
        flat = 0
        for d in range(2, -1, -1):
            periodic = geom[R.PX + d]
            nc = geom[R.NCX + d]
            xd = x[d, i]
            if periodic != 0:
                shift = int(math.floor((xd - lo[d]) / L[d]))
                if shift != 0:
                    xd = xd - S(shift) * L[d]
                    image[d, i] += shift
                    if xd >= hi[d]:
                        xd -= L[d]
                        image[d, i] += 1
                    if xd < lo[d]:
                        xd += L[d]
                        image[d, i] -= 1
                    x[d, i] = xd
            k = int(math.floor((xd - lo[d]) / size[d]))
            k = min(max(k, 0), nc - 1)
            flat = flat * nc + k
        cell_of[i] = flat
        if vbit != 0 and (mask[i] & vbit) != 0:
            e0 = image[0, i] - e0
            e1 = image[1, i] - e1
            e2 = image[2, i] - e2
            if e0 != 0 or e1 != 0 or e2 != 0:
                remap_velocity(v, i, S(e0), S(e1), S(e2), S(r0), S(r1), S(r2), S(r3), S(r4), S(r5))

    return wrap_and_index



_PBC = {}


def lamda_pbc(S):
    """LAMMPS's pbc of one fractional coordinate c with image img in storage dtype S, as a
    device function (c, img) -> (c, img): one period each way, whole periods for an atom
    farther away, then MAX with 0 (the host State.wrap order); shared by the wrap and the
    box flip's remap."""
    if S in _PBC:
        return _PBC[S]
    ONE = S(1.0)
    ZERO = S(0.0)

    @cuda.jit(device=True, inline=True)
    def pbc(c, img):
        if c < ZERO:
            c += ONE
            img -= 1
        if c >= ONE:
            c -= ONE
            img += 1
        if c < ZERO or c >= ONE:  # more than one period away: LAMMPS's remap loops
            s = math.floor(c)
            c -= S(s)
            img += int(s)
            if c >= ONE:
                c -= ONE
                img += 1
        if c < ZERO:
            c = ZERO
        return c, img

    _PBC[S] = pbc
    return pbc


def make_wrap_and_index_tri(prec):
    """Triclinic box: every atom to lamda = h_inv (x - lo), LAMMPS's pbc per periodic
    dimension (one period, then whole periods for a far atom, then MAX with 0), cell =
    floor(lamda nc) clamped, and x = h lamda + lo written back for every atom, in the host
    State.wrap order of operations. h, hinv: LAMMPS's 6-vectors (storage dtype)."""
    S = prec.store
    pbc = lamda_pbc(S)

    def wrap_and_index_tri(ctl, gate, x, image, n, lo, h, hinv, geom, cell_of, v, mask, vbit, r0, r1, r2, r3,
                           r4, r5):
        if ctl[gate] == 0:
            return
        i = cuda.grid(1)
        if i >= n:
            return
        e0 = image[0, i]
        e1 = image[1, i]
        e2 = image[2, i]
        lam = cuda.local.array(3, S)
        d0 = x[0, i] - lo[0]
        d1 = x[1, i] - lo[1]
        d2 = x[2, i] - lo[2]
        lam[0] = hinv[0] * d0 + hinv[5] * d1 + hinv[4] * d2
        lam[1] = hinv[1] * d1 + hinv[3] * d2
        lam[2] = hinv[2] * d2
        flat = 0
        for d in range(2, -1, -1):
            periodic = geom[R.PX + d]
            nc = geom[R.NCX + d]
            c = lam[d]
            if periodic != 0:
                img = image[d, i]
                c, img = pbc(c, img)
                image[d, i] = img
                lam[d] = c
            k = min(max(int(math.floor(c * S(nc))), 0), nc - 1)
            flat = flat * nc + k
        x[0, i] = h[0] * lam[0] + h[5] * lam[1] + h[4] * lam[2] + lo[0]
        x[1, i] = h[1] * lam[1] + h[3] * lam[2] + lo[1]
        x[2, i] = h[2] * lam[2] + lo[2]
        cell_of[i] = flat
        if vbit != 0 and (mask[i] & vbit) != 0:
            e0 = image[0, i] - e0
            e1 = image[1, i] - e1
            e2 = image[2, i] - e2
            if e0 != 0 or e1 != 0 or e2 != 0:
                remap_velocity(v, i, S(e0), S(e1), S(e2), S(r0), S(r1), S(r2), S(r3), S(r4), S(r5))

    return wrap_and_index_tri
