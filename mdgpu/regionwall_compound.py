"""fix wall/region with a union or intersect region (LAMMPS's RegUnion / RegIntersect
surface_interior and surface_exterior) on the host backends, and the cone's parameters.

The contacts of a compound region are those of its sub-regions whose surface point lies on the
compound's surface: for the inside of a union, points no other sub-region matches; for the
inside of an intersection, points every other sub-region matches. The outside surface of
either is the other rule with every sub-region's side flipped (LAMMPS flips them for the
call, so the other sub-regions' matches see the flipped sides too).

Parameters: one float64 array (nsub + 1, NPARAM): row 0 = (compound side in, union?, nsub),
rows 1.. = each sub-region's mdgpu.regionwall row with the side its surface is taken from
(its own side for the compound's inside, flipped for the outside). Everything in float64.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from . import regionwall as rw
from .errors import NotSupportedError


def cone_parameters(region, inside, common):
    """The regionwall row of a cone (``common`` = region_parameters' side, style, cutoff,
    coefficients). A y-axis cone's inner surface is refused: LAMMPS's RegCone (22 Jul 2025)
    pushes an atom at its y ends along z, which mdgpu will not copy and cannot match otherwise."""
    if inside and region.axis == 1:
        raise NotSupportedError("fix wall/region on the inside of a y-axis cone is not supported by mdgpu "
                                "(LAMMPS pushes at its end faces along z)")
    q = rw.region_parameters(rw.CONE, *common, lo=(region.lo, 0.0, 0.0), hi=(region.hi, 0.0, 0.0),
                             center=tuple(region.c), radius=region.radlo, axis=region.axis)
    q[rw.RADHI] = region.radhi
    q[rw.MAXRAD] = max(region.radlo, region.radhi)
    return q


def compound_parameters(region, shape_params):
    """The (nsub + 1, NPARAM) array of a union/intersect region; ``shape_params(sub, inside)``
    = the regionwall row of one sub-region with side ``inside``. Nested union/intersect are
    refused."""
    flip = not region.inside
    rows = [np.zeros(rw.NPARAM)]
    rows[0][0] = 1.0 if region.inside else 0.0
    rows[0][1] = 1.0 if region.kind == "union" else 0.0
    rows[0][2] = len(region.ids)
    if region.kind == "union" and not region.inside:
        raise NotSupportedError("fix wall/region with a union region, side out, is not supported by mdgpu "
                                "(LAMMPS's RegUnion::surface_exterior loses each contact's distance)")
    for sub in region.subs:
        if type(sub).__name__ == "CompoundRegion":
            raise NotSupportedError(f"fix wall/region with a {region.kind} of {sub.kind} regions is not supported "
                                    "by mdgpu")
        rows.append(shape_params(sub, sub.inside != flip))
    return np.array(rows)


@njit(cache=True)
def compound_wall_host(x, f, mask, bit, Q, out, slot):
    """Host loop (storage order), as mdgpu.regionwall.region_wall_host: f += the wall force;
    out[slot] = energy, out[slot+1:slot+4] = force on the wall, out[slot+4] = atoms on the
    wrong side of the compound surface or on it."""
    interior = Q[0, 0] > 0.5
    union = Q[0, 1] > 0.5
    nsub = int(Q[0, 2])
    flip = not interior
    # keep a sub-region's contact when every other sub-region matches its surface point
    # (intersect inside, union outside) or when none does (union inside, intersect outside)
    need_all = union == flip
    cut = Q[1, rw.CUTOFF]
    e = 0.0
    g0 = 0.0
    g1 = 0.0
    g2 = 0.0
    bad = 0.0
    for i in range(x.shape[0]):
        if (mask[i] & bit) == 0:
            continue
        x0, x1, x2 = x[i, 0], x[i, 1], x[i, 2]
        hits = 0
        for j in range(nsub):  # match with the sub-regions' own sides
            if (rw._match(Q[1 + j], x0, x1, x2) != 0) != flip:
                hits += 1
        inside = hits > 0 if union else hits == nsub
        if inside != interior:
            bad += 1.0
            continue
        for k in range(nsub):
            q = Q[1 + k]
            if rw._match(q, x0, x1, x2) != 1:  # wrong side of this sub-surface, or out of reach
                continue
            n = rw._ncontacts(q)
            for m in range(n):
                if n > 1:
                    r, dx, dy, dz = rw._face(q, m, x0, x1, x2)
                else:
                    r, dx, dy, dz = rw._nearest(q, x0, x1, x2)
                if not r < cut:
                    continue
                s0 = x0 - dx
                s1 = x1 - dy
                s2 = x2 - dz
                others = 0
                for j in range(nsub):
                    if j != k and rw._match(Q[1 + j], s0, s1, s2) != 0:
                        others += 1
                if (others != nsub - 1) if need_all else (others != 0):
                    continue
                if r <= 0.0:
                    bad += 1.0
                    continue
                a, b, c, en = rw._contact(q, r, dx, dy, dz)
                f[i, 0] += a
                f[i, 1] += b
                f[i, 2] += c
                e += en
                g0 -= a
                g1 -= b
                g2 -= c
    out[slot] = e
    out[slot + 1] = g0
    out[slot + 2] = g1
    out[slot + 3] = g2
    out[slot + 4] = bad
