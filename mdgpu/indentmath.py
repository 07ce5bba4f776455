"""The per-atom force of fix indent (LAMMPS's FixIndent::post_force, its cone helpers
PointInsideCone / DistanceInteriorPoint / DistanceExteriorPoint, and Domain::minimum_image of
an orthogonal or triclinic box): one plain scalar function used jitted on the host and inlined
on the device, so every backend evaluates the same formula.

Parameters are one float64 array ``p`` (layout below), rebuilt on the host whenever the
indenter moves (variables) and read by the kernels; everything is float64 (the device kernel
reads single-precision positions and widens them first). Units: distance, force, energy of the
run's unit style; K is force/distance^2.
"""
from __future__ import annotations

import math

from numba import njit
from numba.extending import register_jitable

SPHERE, CYLINDER, PLANE, CONE = range(4)
# p layout
GEOM, OUTSIDE, K, K3, RADIUS = 0, 1, 2, 3, 4
CTR = 5          # 3: centre (sphere) or axis point (cylinder), already remapped into the box
CDIM = 8         # cylinder / cone axis, plane normal dimension
PRD = 9          # 3: box lengths
PERIODIC = 12    # 3: 1.0 where the dimension is periodic
PLANE_POS, PLANE_SIDE = 15, 16
RLO, RHI, CLO, CHI = 17, 18, 19, 20   # cone: radii at its ends, its ends along CDIM (remapped)
TILT = 21        # 3: xy, xz, yz of a triclinic box
TRICLINIC = 24   # 1.0 in a triclinic box
NPARAM = 25


def _minimum_image(p, d0, d1, d2):
    """Domain::minimum_image: orthogonal as one shift a dimension; triclinic z, then y, then x,
    a shift along c or b carrying its tilt into the lower dimensions."""
    if p[TRICLINIC] > 0.5:
        if p[PERIODIC + 2] > 0.5 and abs(d2) > 0.5 * p[PRD + 2]:
            if d2 < 0.0:
                d2 += p[PRD + 2]
                d1 += p[TILT + 2]
                d0 += p[TILT + 1]
            else:
                d2 -= p[PRD + 2]
                d1 -= p[TILT + 2]
                d0 -= p[TILT + 1]
        if p[PERIODIC + 1] > 0.5 and abs(d1) > 0.5 * p[PRD + 1]:
            if d1 < 0.0:
                d1 += p[PRD + 1]
                d0 += p[TILT]
            else:
                d1 -= p[PRD + 1]
                d0 -= p[TILT]
        if p[PERIODIC] > 0.5 and abs(d0) > 0.5 * p[PRD]:
            d0 = d0 + p[PRD] if d0 < 0.0 else d0 - p[PRD]
        return d0, d1, d2
    if p[PERIODIC] > 0.5 and abs(d0) > 0.5 * p[PRD]:
        d0 = d0 + p[PRD] if d0 < 0.0 else d0 - p[PRD]
    if p[PERIODIC + 1] > 0.5 and abs(d1) > 0.5 * p[PRD + 1]:
        d1 = d1 + p[PRD + 1] if d1 < 0.0 else d1 - p[PRD + 1]
    if p[PERIODIC + 2] > 0.5 and abs(d2) > 0.5 * p[PRD + 2]:
        d2 = d2 + p[PRD + 2] if d2 < 0.0 else d2 - p[PRD + 2]
    return d0, d1, d2


register_jitable(_minimum_image)


def _segment(a0, a1, a2, b0, b1, b2, c0, c1, c2):
    """Region::point_on_line_segment: the point of segment a-b nearest c."""
    ba0 = b0 - a0
    ba1 = b1 - a1
    ba2 = b2 - a2
    t = ((c0 - a0) * ba0 + (c1 - a1) * ba1 + (c2 - a2) * ba2) / (ba0 * ba0 + ba1 * ba1 + ba2 * ba2)
    if t <= 0.0:
        return a0, a1, a2
    if t >= 1.0:
        return b0, b1, b2
    return a0 + t * ba0, a1 + t * ba1, a2 + t * ba2


register_jitable(_segment)


def _cone_vector(p, x0, x1, x2):
    """(inside, v0, v1, v2): whether (x0, x1, x2) is inside the cone (PointInsideCone) and its
    separation vector from the cone's surface (DistanceInteriorPoint / DistanceExteriorPoint:
    the nearer of the slanted edge and the nearer end disc inside; outside, the nearest of the
    slanted edge and the two end radii, in the plane of the axis and the point)."""
    cdim = int(p[CDIM])
    lo = p[CLO]
    hi = p[CHI]
    c0 = p[CTR]
    c1 = p[CTR + 1]
    c2 = p[CTR + 2]
    xa = x0 if cdim == 0 else (x1 if cdim == 1 else x2)
    e0 = 0.0 if cdim == 0 else x0 - c0
    e1 = 0.0 if cdim == 1 else x1 - c1
    e2 = 0.0 if cdim == 2 else x2 - c2
    r = math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
    rlo = p[RLO]
    rhi = p[RHI]
    inside = not (xa > hi or xa < lo) and not (r > rlo + (xa - lo) * (rhi - rlo) / (hi - lo))
    distsq = 1.0e20
    n0 = n1 = n2 = 0.0
    for seg in range(1 if inside else 3):
        # the slanted edge lo rim -> hi rim; then lo rim -> lo axis point, hi rim -> hi axis point
        rad = rhi if seg == 2 else rlo
        end = hi if seg == 2 else lo
        a0 = end if cdim == 0 else c0 + e0 * rad / r
        a1 = end if cdim == 1 else c1 + e1 * rad / r
        a2 = end if cdim == 2 else c2 + e2 * rad / r
        if seg == 0:
            b0 = hi if cdim == 0 else c0 + e0 * rhi / r
            b1 = hi if cdim == 1 else c1 + e1 * rhi / r
            b2 = hi if cdim == 2 else c2 + e2 * rhi / r
        else:
            b0 = end if cdim == 0 else c0
            b1 = end if cdim == 1 else c1
            b2 = end if cdim == 2 else c2
        s0, s1, s2 = _segment(a0, a1, a2, b0, b1, b2, x0, x1, x2)
        d0 = x0 - s0
        d1 = x1 - s1
        d2 = x2 - s2
        rsq = d0 * d0 + d1 * d1 + d2 * d2
        if rsq < distsq:
            distsq = rsq
            n0, n1, n2 = s0, s1, s2
    if not inside:
        return False, x0 - n0, x1 - n1, x2 - n2
    if (xa - lo) < (hi - xa):
        disk = (xa - lo) * (xa - lo)
        w = xa - lo
    else:
        disk = (hi - xa) * (hi - xa)
        w = xa - hi
    if distsq < disk:
        return True, x0 - n0, x1 - n1, x2 - n2
    return True, w if cdim == 0 else 0.0, w if cdim == 1 else 0.0, w if cdim == 2 else 0.0


register_jitable(_cone_vector)


def _cone_atom(p, x0, x1, x2):
    """fix indent cone: the force along the separation from the cone's centre point, of
    magnitude K dr^2 (dr = distance from the surface), on atoms inside the cone (side out) or
    outside it (side in); energy -K/3 dr^3, as LAMMPS sums it."""
    d0, d1, d2 = _minimum_image(p, x0 - p[CTR], x1 - p[CTR + 1], x2 - p[CTR + 2])
    y0 = d0 + p[CTR]
    y1 = d1 + p[CTR + 1]
    y2 = d2 + p[CTR + 2]
    r = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    inside, v0, v1, v2 = _cone_vector(p, y0, y1, y2)
    if inside != (p[OUTSIDE] > 0.5):
        return 0.0, 0.0, 0.0, 0.0
    dr = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
    fmag = (1.0 if inside else -1.0) * p[K] * dr * dr
    return d0 * fmag / r, d1 * fmag / r, d2 * fmag / r, -p[K3] * dr * dr * dr


register_jitable(_cone_atom)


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
    if geom == CONE:
        return _cone_atom(p, x0, x1, x2)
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
    d0, d1, d2 = _minimum_image(p, d0, d1, d2)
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
# the plain helpers the device version binds to device functions (dependency order); a device
# kernel of the other geometries binds _cone_atom to a stub (backends/cuda/indent.py)
CONE_CALLS = (_segment, _cone_vector, _cone_atom)
indent_atom.device_calls = (_minimum_image,) + CONE_CALLS


def parameters_of_cone(values):
    """Whether a parameter array (mdgpu.indentmath layout) is a cone's."""
    return int(values[GEOM]) == CONE


@njit(cache=True, error_model="numpy")  # a zero division gives inf/nan, as LAMMPS's C++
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
