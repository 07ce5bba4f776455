"""``lattice`` and the lattice points ``create_atoms`` fills, with LAMMPS's conventions.

In ``lj`` units the lattice argument is the reduced number density rho*, and the cubic
lattice constant is a = (nbasis / rho*)^(1/3); in the other unit styles the argument is the
lattice constant itself (distance units). Style ``none`` takes the spacing itself.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import MdgpuError

BASIS = {
    "sc": [(0.0, 0.0, 0.0)],
    "bcc": [(0.0, 0.0, 0.0), (0.5, 0.5, 0.5)],
    "fcc": [(0.0, 0.0, 0.0), (0.5, 0.5, 0.0), (0.5, 0.0, 0.5), (0.0, 0.5, 0.5)],
}


class Lattice:
    """A cubic lattice: ``style`` in sc/bcc/fcc/none, ``a`` the spacing (distance units)."""

    def __init__(self, style: str, value: float, origin=(0.0, 0.0, 0.0), reduced: bool = True):
        """``reduced``: ``value`` is the reduced density (lj units), else the lattice constant."""
        if style not in BASIS and style != "none":
            raise MdgpuError(f"lattice style {style} is not supported by mdgpu (sc, bcc, fcc, none)")
        if not value > 0.0 or math.isinf(value):
            what = "density" if reduced or style == "none" else "constant"
            raise MdgpuError(f"lattice {what} must be a positive number, got {value}")
        self.style = style
        self.origin = tuple(float(o) for o in origin)
        for o in self.origin:
            if not 0.0 <= o < 1.0:
                raise MdgpuError(f"lattice origin must be in [0, 1), got {o}")
        if style == "none":
            self.basis = np.zeros((0, 3))
            self.a = value
        else:
            self.basis = np.array(BASIS[style], dtype=np.float64)
            # lj units: value is the reduced density; the cube volume holds nbasis atoms.
            self.a = (len(self.basis) / value) ** (1.0 / 3.0) if reduced else value

    @property
    def spacing(self) -> np.ndarray:
        return np.array([self.a, self.a, self.a])

    def points_in(self, lo: np.ndarray, hi: np.ndarray, basis_types=None):
        """Lattice points in the box ``[lo, hi]`` (a superset), in LAMMPS's creation order
        (z slowest, then y, x, basis fastest). Returns (positions, basis index)."""
        if self.style == "none":
            raise MdgpuError("cannot create atoms on lattice style none")
        a = self.a
        ranges = []
        for d in range(3):
            imin = math.floor(lo[d] / a - self.origin[d]) - 1
            imax = math.floor(hi[d] / a - self.origin[d]) + 1
            ranges.append((imin, imax))
        ncells = math.prod(float(hi_ - lo_ + 1) for lo_, hi_ in ranges)
        if not ncells * len(self.basis) <= 1e9:  # also catches nan
            raise MdgpuError(f"the region spans {ncells * len(self.basis):.3g} lattice points, "
                             "more than mdgpu can create (1e9)")
        ranges = [np.arange(lo_, hi_ + 1, dtype=np.float64) for lo_, hi_ in ranges]
        k, j, i = np.meshgrid(ranges[2], ranges[1], ranges[0], indexing="ij")
        cells = np.stack([i.ravel(), j.ravel(), k.ravel()], axis=1)
        nb = len(self.basis)
        frac = cells[:, None, :] + self.basis[None, :, :]
        # Same operation order as LAMMPS: (cell + basis) in lattice units, times the spacing,
        # plus the origin offset.
        pos = frac.reshape(-1, 3) * a + np.array(self.origin) * a
        bidx = np.tile(np.arange(nb), len(cells))
        return pos, bidx
