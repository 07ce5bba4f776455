"""The per-atom force of fix wall/region (LAMMPS's FixWallRegion::post_force with its Region's
match and surface_interior/surface_exterior): one plain scalar function used jitted on the host
and inlined on the device. Regions modelled: block (side in) and sphere (side in or out);
interaction styles: mdgpu.wallmath's (lj93 lj126 lj1043 harmonic) with its coefficients.

Parameters are one float64 array ``q`` (layout below); everything is float64. Units: distance,
force, energy of the run's unit style.
"""
from __future__ import annotations

import math

from numba import njit
from numba.extending import register_jitable

from .wallmath import NCOEFF, wall_terms

BLOCK, SPHERE = 0, 1
SHAPE, INTERIOR, LO, HI, CTR, RADIUS, STYLE, CUTOFF, COEFF = 0, 1, 2, 5, 8, 11, 12, 13, 14
NPARAM = COEFF + NCOEFF


def _contact(q, r, dx, dy, dz):
    """(fx, fy, fz, energy) of one contact at distance r along (dx, dy, dz) from the surface."""
    fwall, eng = wall_terms(int(q[STYLE]), r, q[COEFF:COEFF + NCOEFF])
    rinv = 1.0 / r
    return fwall * dx * rinv, fwall * dy * rinv, fwall * dz * rinv, eng


register_jitable(_contact)


def region_wall_atom(q, x0, x1, x2):
    """(fx, fy, fz, energy, bad) on an atom at (x0, x1, x2): the sum over its contacts with the
    region surface within the cutoff; bad = 1 when the atom is outside the region or on its
    surface (LAMMPS's error)."""
    cut = q[CUTOFF]
    fx = fy = fz = e = 0.0
    if int(q[SHAPE]) == BLOCK:
        inside = (q[LO] <= x0 <= q[HI] and q[LO + 1] <= x1 <= q[HI + 1] and q[LO + 2] <= x2 <= q[HI + 2])
        if not inside:
            return 0.0, 0.0, 0.0, 0.0, 1.0
        bad = 0.0
        for d in range(3):
            xd = x0 if d == 0 else (x1 if d == 1 else x2)
            for hi in range(2):
                delta = q[HI + d] - xd if hi == 1 else xd - q[LO + d]
                if delta >= cut:
                    continue
                if delta <= 0.0:
                    bad = 1.0
                    continue
                sign = -delta if hi == 1 else delta
                a, b, c, en = _contact(q, delta, sign if d == 0 else 0.0, sign if d == 1 else 0.0,
                                       sign if d == 2 else 0.0)
                fx += a
                fy += b
                fz += c
                e += en
        return fx, fy, fz, e, bad
    dx = x0 - q[CTR]
    dy = x1 - q[CTR + 1]
    dz = x2 - q[CTR + 2]
    radius = q[RADIUS]
    r = math.sqrt(dx * dx + dy * dy + dz * dz)
    inside = dx * dx + dy * dy + dz * dz <= radius * radius
    if inside != (q[INTERIOR] > 0.5):
        return 0.0, 0.0, 0.0, 0.0, 1.0
    if q[INTERIOR] > 0.5:
        if r == 0.0:
            return 0.0, 0.0, 0.0, 0.0, 0.0
        delta = radius - r
    else:
        delta = r - radius
    if delta >= cut:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    if delta <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 1.0
    s = 1.0 - radius / r
    a, b, c, en = _contact(q, delta, dx * s, dy * s, dz * s)
    return a, b, c, en, 0.0


register_jitable(region_wall_atom)
# the plain helpers the device version binds to device functions (dependency order)
region_wall_atom.device_calls = (wall_terms, _contact)


@njit(cache=True)
def region_wall_host(x, f, mask, bit, q, out, slot):
    """Host loop (storage order): f += the wall force; out[slot] = energy, out[slot+1:slot+4] =
    force on the wall (minus the sum added), out[slot+4] = atoms outside or on the surface."""
    e = 0.0
    g0 = 0.0
    g1 = 0.0
    g2 = 0.0
    bad = 0.0
    for i in range(x.shape[0]):
        if (mask[i] & bit) == 0:
            continue
        fx, fy, fz, ei, b = region_wall_atom(q, x[i, 0], x[i, 1], x[i, 2])
        f[i, 0] += fx
        f[i, 1] += fy
        f[i, 2] += fz
        e += ei
        g0 -= fx
        g1 -= fy
        g2 -= fz
        bad += b
    out[slot] = e
    out[slot + 1] = g0
    out[slot + 2] = g1
    out[slot + 3] = g2
    out[slot + 4] = bad
