"""Simulation state: per-atom arrays and the periodic box, in LAMMPS ``lj`` units.

Arrays are host numpy arrays in atom storage order (not id order); ``ids`` maps storage
order to LAMMPS atom ids (1-based). Backends may keep device copies; the Simulation
syncs them on output steps only.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


# LAMMPS's boundary styles per box face: periodic, fixed, shrink-wrapped, shrink-wrapped
# with the initial box as a minimum.
BOUNDARY_STYLES = "pfsm"
# Shrink-wrapped faces sit this fraction of the initial box length beyond the outermost atom
# (LAMMPS's SMALL in domain.cpp).
SHRINK_PAD = 1.0e-4


@dataclass
class Box:
    """Orthogonal box ``[lo, hi)`` per dimension (distance units).

    ``boundary``: per dimension a (lo, hi) pair of LAMMPS boundary styles p|f|s|m (default:
    from ``periodic``); ``periodic`` follows it. In 2-D z stays periodic but holds one layer
    of atoms: no images are made along z (``image_periodic``)."""

    lo: np.ndarray
    hi: np.ndarray
    periodic: tuple = (True, True, True)
    # 2 or 3 (LAMMPS's ``dimension``): in 2-D the "volume" of thermo and pressure is the area.
    dimension: int = 3
    boundary: tuple = None
    # Shrink-wrap padding per dimension and the 'm' minimum bounds, fixed when the box is made
    # (LAMMPS's set_initial_box): see mdgpu.domain.
    pad: np.ndarray = None
    min_lo: np.ndarray = None
    min_hi: np.ndarray = None
    # True while a fix changes the box (LAMMPS's domain->box_change, set at each run's set-up
    # from the fixes' ``box_change``): neighbour checks then shrink the trigger as LAMMPS does.
    changing: bool = False

    def __post_init__(self):
        if self.boundary is None:
            self.boundary = tuple(("p", "p") if p else ("f", "f") for p in self.periodic)
        self.boundary = tuple(tuple(b) for b in self.boundary)
        self.periodic = tuple(b[0] == "p" for b in self.boundary)
        if self.pad is None:
            self.pad = SHRINK_PAD * (np.asarray(self.hi, dtype=np.float64) - np.asarray(self.lo, dtype=np.float64))
            self.min_lo = np.array(self.lo, dtype=np.float64)
            self.min_hi = np.array(self.hi, dtype=np.float64)

    @property
    def image_periodic(self) -> tuple:
        """Dimensions in which atoms have periodic images: not z in 2-D."""
        return tuple(p and d < self.dimension for d, p in enumerate(self.periodic))

    @property
    def shrink_wrapped(self) -> bool:
        return any(s in "sm" for b in self.boundary for s in b)

    @property
    def has_fixed_face(self) -> bool:
        return any(s == "f" for b in self.boundary for s in b)

    @property
    def boundary_string(self) -> str:
        """LAMMPS's dump header form, e.g. ``pp fs mm``."""
        return " ".join(b[0] + b[1] for b in self.boundary)

    @property
    def lengths(self) -> np.ndarray:
        return self.hi - self.lo

    @property
    def volume(self) -> float:
        L = self.lengths
        if self.dimension == 2:
            return float(L[0] * L[1])
        return float(L[0] * L[1] * L[2])


@dataclass
class State:
    """Positions x, velocities v, forces f (N x 3 float64), types (1-based), ids, image flags."""

    box: Box
    ntypes: int
    x: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    v: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    f: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    types: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int32))
    ids: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    image: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), dtype=np.int32))
    # Group membership bits (bit 0 = group all), as LAMMPS's per-atom mask.
    mask: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int32))
    # Per-type masses, index 0 unused so that mass[type] works with LAMMPS's 1-based types.
    mass: np.ndarray = None
    mass_set: np.ndarray = None

    def __post_init__(self):
        if self.mass is None:
            self.mass = np.zeros(self.ntypes + 1)
            self.mass_set = np.zeros(self.ntypes + 1, dtype=bool)

    @property
    def natoms(self) -> int:
        return len(self.x)

    def add_atoms(self, positions: np.ndarray, atom_type: int) -> None:
        """Append atoms of one type at ``positions`` (n x 3); ids continue from the largest id."""
        n = len(positions)
        if n == 0:
            return
        start = int(self.ids.max()) + 1 if len(self.ids) else 1
        self.x = np.concatenate([self.x, np.asarray(positions, dtype=np.float64).reshape(n, 3)])
        self.v = np.concatenate([self.v, np.zeros((n, 3))])
        self.f = np.concatenate([self.f, np.zeros((n, 3))])
        self.types = np.concatenate([self.types, np.full(n, atom_type, dtype=np.int32)])
        self.ids = np.concatenate([self.ids, np.arange(start, start + n, dtype=np.int64)])
        self.image = np.concatenate([self.image, np.zeros((n, 3), dtype=np.int32)])
        self.mask = np.concatenate([self.mask, np.ones(n, dtype=np.int32)])

    def per_atom_mass(self) -> np.ndarray:
        return self.mass[self.types]

    def permute(self, order: np.ndarray) -> None:
        """Reorder atom storage (e.g. into cell order); ids travel with their atoms."""
        for name in ("x", "v", "f", "types", "ids", "image", "mask"):
            setattr(self, name, np.ascontiguousarray(getattr(self, name)[order]))

    def remove(self, drop: np.ndarray) -> None:
        """Delete the atoms where ``drop`` is True; the others keep their storage order."""
        keep = ~np.asarray(drop, dtype=bool)
        for name in ("x", "v", "f", "types", "ids", "image", "mask"):
            setattr(self, name, np.ascontiguousarray(getattr(self, name)[keep]))

    def in_group(self, bit: int) -> np.ndarray:
        return (self.mask & bit) != 0

    def unwrapped(self) -> np.ndarray:
        return self.x + self.image * self.box.lengths

    def wrapped(self):
        """(x, image) mapped into [lo, hi) in periodic dimensions, without touching the state."""
        x = self.x.copy()
        image = self.image.copy()
        L = self.box.lengths
        for d in range(3):
            if not self.box.periodic[d]:
                continue
            shift = np.floor((x[:, d] - self.box.lo[d]) / L[d]).astype(np.int32)
            if shift.any():
                x[:, d] -= shift * L[d]
                image[:, d] += shift
                # Rounding can leave x == hi after subtracting; keep the half-open interval.
                over = x[:, d] >= self.box.hi[d]
                x[over, d] -= L[d]
                image[over, d] += 1
                under = x[:, d] < self.box.lo[d]
                x[under, d] += L[d]
                image[under, d] -= 1
        return x, image

    def wrap(self) -> None:
        """Map positions into [lo, hi) in periodic dimensions, updating image flags."""
        self.x, self.image = self.wrapped()
