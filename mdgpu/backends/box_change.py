"""Box changes on host arrays (the reference and cpu backends) and LAMMPS's neighbour trigger
for a changing box.

``dilate_host``: LAMMPS's remap for an orthogonal box. The new bounds are
(old - fixed point) * factor + fixed point in the changed dimensions; atoms of the group go
through lamda coordinates, lamda = (x - lo_old) / L_old as LAMMPS forms it (h_inv * delta,
h_inv = 1 / L), x = L_new lamda + lo_new, in every dimension (LAMMPS maps all three, so
unchanged ones round-trip too). float64 throughout.

``flip_host``: LAMMPS's box flip (fix deform / fix npt pre_exchange): the tilts jump by one box
length, the image flags follow (Domain::image_flip) so unwrapped positions are unchanged, and
every atom is remapped into the new box (Domain::remap: lamda, one period at a time per
periodic dimension, back to box coordinates).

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


def set_box_host(state, sel, lo, hi, tilt):
    """Backend.box_set on host arrays: the atoms of ``sel`` (None: none) through lamda."""
    box = state.box
    lam = None
    if sel is not None and sel.any():
        lam = box.x2lamda(state.x[sel])
    box.lo = np.array(lo, dtype=np.float64)
    box.hi = np.array(hi, dtype=np.float64)
    box.yz, box.xz, box.xy = float(tilt[0]), float(tilt[1]), float(tilt[2])
    if lam is not None:
        state.x[sel] = box.lamda2x(lam)


def corners(box):
    """LAMMPS's box_corners: the 8 corners (8 x 3) of the box, lamda (0|1)^3 through lamda2x
    in its order (x fastest)."""
    lam = np.array([[a, b, c] for c in (0.0, 1.0) for b in (0.0, 1.0) for a in (0.0, 1.0)])
    return box.lamda2x(lam)


def trigger_sq_tri(box, corners_hold, skin):
    """Neighbor::check_distance for a changing triclinic box: the skin is reduced by the two
    largest corner displacements as LAMMPS picks them (a corner that is not a new maximum
    only competes for the second place)."""
    c = corners(box)
    delta1 = delta2 = 0.0
    for i in range(8):
        d = c[i] - corners_hold[i]
        delta = math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
        if delta > delta1:
            delta1 = delta
        elif delta > delta2:
            delta2 = delta
    delta = 0.5 * (skin - (delta1 + delta2))
    if delta < 0.0:
        delta = 0.0
    return delta * delta


def flip_images(image, flips):
    """Domain::image_flip in place: edge vectors b' = b + m a, c' = c + p b + n a for
    ``flips`` = (m, n, p) = (flipxy, flipxz, flipyz), so an atom's images become
    y' = y - p z, then x' = x - m y' - n z (the unwrapped position stays the same)."""
    m, n, p = (int(f) for f in flips)
    if p:
        image[:, 1] -= p * image[:, 2]
    if m or n:
        image[:, 0] -= m * image[:, 1] + n * image[:, 2]


def flip_host(state, flips, tilt):
    """The flip on host arrays: tilts (yz, xz, xy) = ``tilt``, images through flip_images,
    then every atom remapped into the new box (State.wrapped: LAMMPS's remap, which moves no
    velocity, unlike the pbc of a remap-v deform). Returns the displacement (n x 3) the remap
    gave each atom."""
    box = state.box
    box.yz, box.xz, box.xy = float(tilt[0]), float(tilt[1]), float(tilt[2])
    flip_images(state.image, flips)
    old = state.x
    state.x, state.image = state.wrapped()
    return state.x - old
