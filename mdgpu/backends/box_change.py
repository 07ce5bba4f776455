"""Box changes on host arrays (the reference and cpu backends) and LAMMPS's neighbour trigger
for a changing box.

``dilate_host``: LAMMPS's remap for an orthogonal box. The new bounds are
(old - fixed point) * factor + fixed point in the changed dimensions; atoms of the group go
through lamda coordinates, lamda = (x - lo_old) / L_old as LAMMPS forms it (h_inv * delta,
h_inv = 1 / L), x = L_new lamda + lo_new, in every dimension (LAMMPS maps all three, so
unchanged ones round-trip too). float64 throughout.

``remap_host``: the same for a triclinic box whose lo, hi and tilts the fix computed (FixNH's
remap): x2lamda in the old box, lamda2x in the new one, both in LAMMPS's operation order.

``trigger_sq``: Neighbor::check_distance with a changing box: the skin is reduced by how far
the lo and hi corners moved since the last build, trigger = (skin - |dlo| - |dhi|) / 2; for a
triclinic box by the two largest moves of its eight corners (LAMMPS's running pair).
"""
from __future__ import annotations

import math

import numpy as np


def new_bounds(lo, hi, s, slot, dims):
    """(lo, hi) after the dilation held at s[slot:slot+6] (see Backend.box_dilate)."""
    lo_new, hi_new = lo.copy(), hi.copy()
    for d in range(3):
        if dims[d]:
            f, fp = s[slot + d], s[slot + 3 + d]
            lo_new[d] = (lo[d] - fp) * f + fp
            hi_new[d] = (hi[d] - fp) * f + fp
    return lo_new, hi_new


def dilate_host(state, sel, s, slot, dims):
    box = state.box
    lo = np.asarray(box.lo, dtype=np.float64).copy()
    hi = np.asarray(box.hi, dtype=np.float64).copy()
    h_inv = 1.0 / (hi - lo)
    lo_new, hi_new = new_bounds(lo, hi, s, slot, dims)
    h = hi_new - lo_new
    x = state.x
    if sel.all():
        x[:] = h * (h_inv * (x - lo)) + lo_new
    elif sel.any():
        x[sel] = h * (h_inv * (x[sel] - lo)) + lo_new
    box.lo, box.hi = lo_new, hi_new
    s[slot + 6:slot + 9] = lo_new
    s[slot + 9:slot + 12] = hi_new


def remap_host(state, sel, s, slot):
    """Set the box to lo = s[slot:slot+3], hi = s[slot+3:slot+6], (yz, xz, xy) =
    s[slot+6:slot+9]; atoms in ``sel`` keep their fractional coordinates."""
    box = state.box
    x = state.x
    take = slice(None) if sel.all() else sel
    lam = box.x2lamda(x[take]) if sel.any() else None
    box.lo = np.array(s[slot:slot + 3], dtype=np.float64)
    box.hi = np.array(s[slot + 3:slot + 6], dtype=np.float64)
    box.yz, box.xz, box.xy = float(s[slot + 6]), float(s[slot + 7]), float(s[slot + 8])
    if lam is not None:
        x[take] = box.lamda2x(lam)


def corners(box) -> np.ndarray:
    """Domain::box_corners: the eight corners (8 x 3), lamda (0|1) with x fastest."""
    lam = np.array([[i & 1, (i >> 1) & 1, (i >> 2) & 1] for i in range(8)], dtype=np.float64)
    return box.lamda2x(lam)


def checks_box(box) -> bool:
    """LAMMPS's boxcheck: a fix changes the box and some dimension is periodic."""
    return bool(getattr(box, "changing", False)) and any(box.image_periodic)


def trigger_sq(box, lo_hold, hi_hold, skin, corners_hold=None):
    """Squared displacement that triggers a rebuild once the box moved since the last build."""
    if box.triclinic and corners_hold is not None:
        delta1 = delta2 = 0.0
        for c, h in zip(corners(box), corners_hold):
            d = c - h
            delta = math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
            if delta > delta1:
                delta1 = delta
            elif delta > delta2:
                delta2 = delta
        delta = max(0.5 * (skin - (delta1 + delta2)), 0.0)
        return delta * delta
    d = np.asarray(box.lo, dtype=np.float64) - lo_hold
    delta1 = math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    d = np.asarray(box.hi, dtype=np.float64) - hi_hold
    delta2 = math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    delta = 0.5 * (skin - (delta1 + delta2))
    if delta < 0.0:
        delta = 0.0
    return delta * delta
