"""Box boundaries as LAMMPS's Domain treats them: shrink-wrapping and atoms lost through
fixed faces (orthogonal boxes, one process).

Boundary styles per face (``Box.boundary``): ``p`` periodic (both faces), ``f`` fixed,
``s`` shrink-wrapped (the face follows the outermost atom, padded by ``Box.pad``), ``m``
shrink-wrapped but never inside the face's initial position. The box is reset at a run's
set-up and at every neighbour rebuild, before atoms outside a non-periodic face are dropped
(LAMMPS drops them in its atom exchange, which follows the reset). Distances in box units.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .errors import MdgpuError, NotSupportedError
from .state import SHRINK_PAD, Box


def set_initial_box(box: Box) -> None:
    """LAMMPS's set_initial_box when a box is made (create_box, read_data): the padding is a
    fraction of the box lengths now, ``s`` faces move out by it, ``m`` faces record their
    position as the minimum extent."""
    box.lo = np.array(box.lo, dtype=np.float64)
    box.hi = np.array(box.hi, dtype=np.float64)
    box.pad = SHRINK_PAD * (box.hi - box.lo)
    box.min_lo = box.lo.copy()
    box.min_hi = box.hi.copy()
    for d, (lo_s, hi_s) in enumerate(box.boundary):
        if lo_s == "s":
            box.lo[d] -= box.pad[d]
        if hi_s == "s":
            box.hi[d] += box.pad[d]


def check_tilt(box: Box):
    """LAMMPS's tilt rules when a box is made or changed: a 2-D box cannot tilt in z; a tilt
    over half the length it is sheared along, in a periodic dimension, only warns (current
    LAMMPS has no small/large setting). Returns the warning line or None."""
    if not box.triclinic:
        return None
    if box.shrink_wrapped:
        raise NotSupportedError("shrink-wrapped boundaries of a triclinic box are not supported by mdgpu")
    if box.dimension == 2 and (box.xz != 0.0 or box.yz != 0.0):
        raise MdgpuError("Cannot skew triclinic box in z for 2d simulation")
    L = box.lengths
    if ((abs(box.xy / L[1]) > 0.5 and box.periodic[1]) or (abs(box.xz / L[2]) > 0.5 and box.periodic[2])
            or (abs(box.yz / L[2]) > 0.5 and box.periodic[2])):
        return "WARNING: Triclinic box skew is large. LAMMPS will run inefficiently."
    return None


BOX_PARAMS = ("x", "y", "z", "yz", "xz", "xy")


def check_box_changes(fixes) -> None:
    """LAMMPS's Domain::init refusal of two fixes changing one box parameter: each fix's
    ``box_params()`` gives the six it changes (x y z yz xz xy, LAMMPS's BOX_CHANGE_X ...)."""
    counts = [0] * 6
    for fix in fixes:
        params = getattr(fix, "box_params", None)
        if params is not None:
            for k, flag in enumerate(params()):
                counts[k] += bool(flag)
    for k, name in enumerate(BOX_PARAMS):
        if counts[k] > 1:
            raise MdgpuError(f"Must not have multiple fixes change box parameter {name}")


def wrapped_bounds(box: Box, xmin: np.ndarray, xmax: np.ndarray):
    """New (lo, hi) of a shrink-wrapped box from the atoms' extent per dimension (LAMMPS's
    reset_box): s faces at extent -/+ pad, m faces no closer than their initial position;
    other faces unchanged."""
    lo, hi = box.lo.copy(), box.hi.copy()
    for d, (lo_s, hi_s) in enumerate(box.boundary):
        if box.periodic[d]:
            continue
        if lo_s == "s":
            lo[d] = xmin[d] - box.pad[d]
        elif lo_s == "m":
            lo[d] = min(xmin[d] - box.pad[d], box.min_lo[d])
        if hi_s == "s":
            hi[d] = xmax[d] + box.pad[d]
        elif hi_s == "m":
            hi[d] = max(xmax[d] + box.pad[d], box.min_hi[d])
        if lo[d] > hi[d]:
            raise MdgpuError("Illegal simulation box")
    return lo, hi


def reset_box(box: Box, x: np.ndarray) -> None:
    """Shrink-wrap ``box`` around positions ``x`` (N x 3); nothing for an empty system."""
    if not box.shrink_wrapped or len(x) == 0:
        return
    xmin, xmax = _extent(np.ascontiguousarray(x, dtype=np.float64))
    box.lo, box.hi = wrapped_bounds(box, xmin, xmax)


def outside(box: Box, x: np.ndarray) -> np.ndarray:
    """Atoms outside ``[lo, hi)`` in a non-periodic dimension: the ones LAMMPS loses. After
    :func:`reset_box` only fixed faces can have any, so only those are tested."""
    flo = np.array([b[0] == "f" for b in box.boundary])
    fhi = np.array([b[1] == "f" for b in box.boundary])
    out = np.zeros(len(x), dtype=np.bool_)
    if flo.any() or fhi.any():
        if box.triclinic:  # the faces of a tilted box are planes of constant lamda
            lam = box.x2lamda(np.asarray(x, dtype=np.float64).reshape(-1, 3))
            _beyond_fixed(lam, np.zeros(3), np.ones(3), flo, fhi, out)
        else:
            _beyond_fixed(np.ascontiguousarray(x, dtype=np.float64), box.lo, box.hi, flo, fhi, out)
    return out


@njit(cache=True)
def _extent(x):
    """Per-dimension min and max of positions (N x 3), one pass (rebuild steps only)."""
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for i in range(x.shape[0]):
        for d in range(3):
            v = x[i, d]
            if v < lo[d]:
                lo[d] = v
            if v > hi[d]:
                hi[d] = v
    return lo, hi


@njit(cache=True)
def _beyond_fixed(x, lo, hi, flo, fhi, out):
    for i in range(x.shape[0]):
        for d in range(3):
            if (flo[d] and x[i, d] < lo[d]) or (fhi[d] and x[i, d] >= hi[d]):
                out[i] = True
