"""Box changes on host arrays (the reference and cpu backends) and LAMMPS's neighbour trigger
for a changing box.

``dilate_host``: LAMMPS's remap for an orthogonal box. The new bounds are
(old - fixed point) * factor + fixed point in the changed dimensions; atoms of the group go
through lamda coordinates, lamda = (x - lo_old) / L_old as LAMMPS forms it (h_inv * delta,
h_inv = 1 / L), x = L_new lamda + lo_new, in every dimension (LAMMPS maps all three, so
unchanged ones round-trip too). float64 throughout.

``trigger_sq``: Neighbor::check_distance with a changing box: the skin is reduced by how far
the lo and hi corners moved since the last build, trigger = (skin - |dlo| - |dhi|) / 2.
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


def checks_box(box) -> bool:
    """LAMMPS's boxcheck: a fix changes the box and some dimension is periodic."""
    return bool(getattr(box, "changing", False)) and any(box.image_periodic)


def trigger_sq(box, lo_hold, hi_hold, skin):
    """Squared displacement that triggers a rebuild once the box moved since the last build."""
    d = np.asarray(box.lo, dtype=np.float64) - lo_hold
    delta1 = math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    d = np.asarray(box.hi, dtype=np.float64) - hi_hold
    delta2 = math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    delta = 0.5 * (skin - (delta1 + delta2))
    if delta < 0.0:
        delta = 0.0
    return delta * delta
