"""The per-atom force of fix indent (LAMMPS's FixIndent::post_force): one plain scalar function
used jitted on the host and inlined on the device, so every backend evaluates the same formula.

Parameters are one float64 array ``p`` (layout below), rebuilt on the host whenever the
indenter moves (variables) and read by the kernels; everything is float64 (the device kernel
reads single-precision positions and widens them first). Units: distance, force, energy of the
run's unit style; K is force/distance^2.
"""
from __future__ import annotations

import math

from numba import njit
from numba.extending import register_jitable

SPHERE, CYLINDER, PLANE = range(3)
# p layout
GEOM, OUTSIDE, K, K3, RADIUS = 0, 1, 2, 3, 4
CTR = 5          # 3: centre (sphere) or axis point (cylinder), already remapped into the box
CDIM = 8         # cylinder axis / plane normal dimension
PRD = 9          # 3: box lengths
PERIODIC = 12    # 3: 1.0 where the dimension is periodic
PLANE_POS, PLANE_SIDE = 15, 16
NPARAM = 17


def indent_atom(p, x0, x1, x2):
    """(fx, fy, fz, energy) the indenter puts on an atom at (x0, x1, x2); all zero when the
    atom is clear of it. energy = -K/3 dr^3 (dr < 0: the overlap)."""
    geom = int(p[GEOM])
    k = p[K]
    if geom == PLANE:
        cdim = int(p[CDIM])
        xc = x0 if cdim == 0 else (x1 if cdim == 1 else x2)
        side = p[PLANE_SIDE]
        dr = side * (p[PLANE_POS] - xc)
        if dr >= 0.0:
            return 0.0, 0.0, 0.0, 0.0
        fatom = -side * k * dr * dr
        e = -p[K3] * dr * dr * dr
        if cdim == 0:
            return fatom, 0.0, 0.0, e
        if cdim == 1:
            return 0.0, fatom, 0.0, e
        return 0.0, 0.0, fatom, e
    d0 = x0 - p[CTR]
    d1 = x1 - p[CTR + 1]
    d2 = x2 - p[CTR + 2]
    if geom == CYLINDER:
        cdim = int(p[CDIM])
        if cdim == 0:
            d0 = 0.0
        elif cdim == 1:
            d1 = 0.0
        else:
            d2 = 0.0
    # minimum image in the periodic dimensions (orthogonal box), as Domain::minimum_image
    if p[PERIODIC] > 0.5 and abs(d0) > 0.5 * p[PRD]:
        d0 = d0 + p[PRD] if d0 < 0.0 else d0 - p[PRD]
    if p[PERIODIC + 1] > 0.5 and abs(d1) > 0.5 * p[PRD + 1]:
        d1 = d1 + p[PRD + 1] if d1 < 0.0 else d1 - p[PRD + 1]
    if p[PERIODIC + 2] > 0.5 and abs(d2) > 0.5 * p[PRD + 2]:
        d2 = d2 + p[PRD + 2] if d2 < 0.0 else d2 - p[PRD + 2]
    r = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    if p[OUTSIDE] > 0.5:
        dr = r - p[RADIUS]
        fmag = k * dr * dr
    else:
        dr = p[RADIUS] - r
        fmag = -k * dr * dr
    if dr >= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    return d0 * fmag / r, d1 * fmag / r, d2 * fmag / r, -p[K3] * dr * dr * dr


register_jitable(indent_atom)


@njit(cache=True)
def indent_host(x, f, mask, bit, p, out, slot):
    """Host loop (storage order): f += the indenter force; out[slot] = energy,
    out[slot+1:slot+4] = force on the indenter (minus the sum added to the atoms)."""
    e = 0.0
    g0 = 0.0
    g1 = 0.0
    g2 = 0.0
    for i in range(x.shape[0]):
        if (mask[i] & bit) == 0:
            continue
        fx, fy, fz, ei = indent_atom(p, x[i, 0], x[i, 1], x[i, 2])
        if ei == 0.0 and fx == 0.0 and fy == 0.0 and fz == 0.0:
            continue
        f[i, 0] += fx
        f[i, 1] += fy
        f[i, 2] += fz
        e += ei
        g0 -= fx
        g1 -= fy
        g2 -= fz
    out[slot] = e
    out[slot + 1] = g0
    out[slot + 2] = g1
    out[slot + 3] = g2
