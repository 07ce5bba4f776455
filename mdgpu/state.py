"""Simulation state: per-atom arrays and the periodic box, in LAMMPS ``lj`` units.

Arrays are host numpy arrays in atom storage order (not id order); ``ids`` maps storage
order to LAMMPS atom ids (1-based). Backends may keep device copies; the Simulation
syncs them on output steps only.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import math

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
    # Tilt factors (distance): LAMMPS's edge vectors a = (lx, 0, 0), b = (xy, ly, 0),
    # c = (xz, yz, lz) from lo; ``triclinic`` as LAMMPS's domain->triclinic (a prism box, even
    # with zero tilts). lo/hi stay LAMMPS's boxlo/boxhi, not the bounding box.
    xy: float = 0.0
    xz: float = 0.0
    yz: float = 0.0
    triclinic: bool = False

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
    def h(self) -> np.ndarray:
        """LAMMPS's h: (lx, ly, lz, yz, xz, xy)."""
        L = self.lengths
        return np.array([L[0], L[1], L[2], self.yz, self.xz, self.xy], dtype=np.float64)

    @property
    def h_inv(self) -> np.ndarray:
        """LAMMPS's h_inv, formed as Domain::set_global_box does."""
        h = self.h
        return np.array([1.0 / h[0], 1.0 / h[1], 1.0 / h[2], -h[3] / (h[1] * h[2]),
                         (h[3] * h[5] - h[1] * h[4]) / (h[0] * h[1] * h[2]), -h[5] / (h[0] * h[1])])

    def x2lamda(self, x: np.ndarray) -> np.ndarray:
        """Box to fractional (lamda) coordinates, n x 3, in LAMMPS's operation order."""
        hi = self.h_inv
        lo = np.asarray(self.lo, dtype=np.float64)
        d0, d1, d2 = x[:, 0] - lo[0], x[:, 1] - lo[1], x[:, 2] - lo[2]
        out = np.empty((len(x), 3))
        out[:, 0] = hi[0] * d0 + hi[5] * d1 + hi[4] * d2
        out[:, 1] = hi[1] * d1 + hi[3] * d2
        out[:, 2] = hi[2] * d2
        return out

    def lamda2x(self, lam: np.ndarray) -> np.ndarray:
        """Fractional (lamda) to box coordinates, n x 3, in LAMMPS's operation order."""
        h = self.h
        lo = np.asarray(self.lo, dtype=np.float64)
        out = np.empty((len(lam), 3))
        out[:, 0] = h[0] * lam[:, 0] + h[5] * lam[:, 1] + h[4] * lam[:, 2] + lo[0]
        out[:, 1] = h[1] * lam[:, 1] + h[3] * lam[:, 2] + lo[1]
        out[:, 2] = h[2] * lam[:, 2] + lo[2]
        return out

    def image_shift(self, image: np.ndarray) -> np.ndarray:
        """Cartesian shift (n x 3) of integer image vectors (n x 3): n0 a + n1 b + n2 c,
        formed as LAMMPS's comm shift (n0 lx + n1 xy + n2 xz, n1 ly + n2 yz, n2 lz)."""
        L = self.lengths
        im = np.asarray(image, dtype=np.float64).reshape(-1, 3)
        out = np.empty_like(im)
        out[:, 0] = im[:, 0] * L[0] + im[:, 1] * self.xy + im[:, 2] * self.xz
        out[:, 1] = im[:, 1] * L[1] + im[:, 2] * self.yz
        out[:, 2] = im[:, 2] * L[2]
        return out

    @property
    def cell_matrix(self) -> np.ndarray:
        """Rows a, b, c (the edge vectors)."""
        L = self.lengths
        return np.array([[L[0], 0.0, 0.0], [self.xy, L[1], 0.0], [self.xz, self.yz, L[2]]])

    def lamda_cutoff(self, cut: float) -> np.ndarray:
        """Per dimension, the largest change of a fractional coordinate over a distance
        ``cut``: cut / (the box's width perpendicular to the other two edge vectors)."""
        hi = self.h_inv
        return cut * np.array([math.sqrt(hi[0] ** 2 + hi[5] ** 2 + hi[4] ** 2),
                               math.sqrt(hi[1] ** 2 + hi[3] ** 2), abs(hi[2])])

    @property
    def bounds(self):
        """LAMMPS's bounding box (boxlo_bound, boxhi_bound) of the tilted box."""
        lo = np.array(self.lo, dtype=np.float64)
        hi = np.array(self.hi, dtype=np.float64)
        if not self.triclinic:
            return lo, hi
        blo, bhi = lo.copy(), hi.copy()
        blo[0] = min(lo[0], lo[0] + self.xy)
        blo[0] = min(blo[0], blo[0] + self.xz)
        blo[1] = min(lo[1], lo[1] + self.yz)
        bhi[0] = max(hi[0], hi[0] + self.xy)
        bhi[0] = max(bhi[0], bhi[0] + self.xz)
        bhi[1] = max(hi[1], hi[1] + self.yz)
        return blo, bhi

    def minimum_image(self, d: np.ndarray) -> np.ndarray:
        """Separations (n x 3) mapped to their nearest periodic image, as LAMMPS's
        Domain::minimum_image (z, then y, then x for a triclinic box)."""
        d = np.array(d, dtype=np.float64).reshape(-1, 3)
        L = self.lengths
        per = self.image_periodic
        for k in (2, 1, 0):
            if not per[k]:
                continue
            for _ in range(64):
                far = np.abs(d[:, k]) > 0.5 * L[k]
                if not far.any():
                    break
                sgn = np.where(d[far, k] < 0.0, 1.0, -1.0)
                d[far, k] += sgn * L[k]
                if self.triclinic and k == 2:
                    d[far, 1] += sgn * self.yz
                    d[far, 0] += sgn * self.xz
                elif self.triclinic and k == 1:
                    d[far, 0] += sgn * self.xy
        return d

    @property
    def volume(self) -> float:
        L = self.lengths
        if self.dimension == 2:
            return float(L[0] * L[1])
        return float(L[0] * L[1] * L[2])


def cell_parameters(box: Box):
    """(a, b, c, alpha, beta, gamma): edge lengths (distance) and angles (degrees) as
    LAMMPS's thermo cella ... cellgamma; 90 degrees exactly for an orthogonal box."""
    h = box.h
    if not box.triclinic:
        return float(h[0]), float(h[1]), float(h[2]), 90.0, 90.0, 90.0
    b = math.sqrt(h[1] * h[1] + h[5] * h[5])
    c = math.sqrt(h[2] * h[2] + h[3] * h[3] + h[4] * h[4])
    alpha = math.acos((h[5] * h[4] + h[1] * h[3]) / math.sqrt((h[1] * h[1] + h[5] * h[5]) *
                                                              (h[2] * h[2] + h[3] * h[3] + h[4] * h[4])))
    beta = math.acos(h[4] / c)
    gamma = math.acos(h[5] / b)
    return float(h[0]), b, c, alpha * 180.0 / math.pi, beta * 180.0 / math.pi, gamma * 180.0 / math.pi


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
    # Custom per-atom properties (fix property/atom: "i_name"/"d_name" -> N or N x cols array,
    # int32 or float64), in storage order. Host-only: every permutation, removal and addition
    # below applies to them; a device backend that reorders on its own calls follow_ids.
    custom: dict = field(default_factory=dict)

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
        for k, a in self.custom.items():  # new atoms start at zero, as LAMMPS's grow
            self.custom[k] = np.concatenate([a, np.zeros((n,) + a.shape[1:], dtype=a.dtype)])

    def per_atom_mass(self) -> np.ndarray:
        return self.mass[self.types]

    def permute(self, order: np.ndarray) -> None:
        """Reorder atom storage (e.g. into cell order); ids travel with their atoms."""
        for name in ("x", "v", "f", "types", "ids", "image", "mask"):
            setattr(self, name, np.ascontiguousarray(getattr(self, name)[order]))
        for k, a in self.custom.items():
            self.custom[k] = np.ascontiguousarray(a[order])

    def follow_ids(self, new_ids: np.ndarray) -> None:
        """Reorder the custom properties for a storage order a backend made elsewhere (the
        cuda backend reorders on the device and reports only the new ids): ``new_ids`` are
        the same atoms' ids in their new order; call before ``ids`` is replaced."""
        if not self.custom or len(new_ids) != len(self.ids) or np.array_equal(new_ids, self.ids):
            return
        sorter = np.argsort(self.ids, kind="stable")
        order = sorter[np.searchsorted(self.ids, new_ids, sorter=sorter)]
        for k, a in self.custom.items():
            self.custom[k] = np.ascontiguousarray(a[order])

    def remove(self, drop: np.ndarray) -> None:
        """Delete the atoms where ``drop`` is True; the others keep their storage order."""
        keep = ~np.asarray(drop, dtype=bool)
        for name in ("x", "v", "f", "types", "ids", "image", "mask"):
            setattr(self, name, np.ascontiguousarray(getattr(self, name)[keep]))
        for k, a in self.custom.items():
            self.custom[k] = np.ascontiguousarray(a[keep])

    def in_group(self, bit: int) -> np.ndarray:
        return (self.mask & bit) != 0

    def unwrapped(self) -> np.ndarray:
        box = self.box
        if box.triclinic:
            # LAMMPS's unmap: x + h0 ix + h5 iy + h4 iz, y + h1 iy + h3 iz, z + h2 iz
            h = box.h
            im = self.image.astype(np.float64)
            out = np.empty_like(self.x)
            out[:, 0] = self.x[:, 0] + h[0] * im[:, 0] + h[5] * im[:, 1] + h[4] * im[:, 2]
            out[:, 1] = self.x[:, 1] + h[1] * im[:, 1] + h[3] * im[:, 2]
            out[:, 2] = self.x[:, 2] + h[2] * im[:, 2]
            return out
        return self.x + self.image * box.lengths

    def _wrapped_triclinic(self):
        """LAMMPS's triclinic pbc(): every atom goes to lamda coordinates, is mapped into
        [0, 1) per periodic dimension (one period, then MAX with 0), and back: positions are
        round-tripped through lamda even when they do not move, as LAMMPS does at each
        reneighbouring."""
        box = self.box
        lam = box.x2lamda(self.x)
        image = self.image.copy()
        for d in range(3):
            if not box.periodic[d]:
                continue
            c = lam[:, d]
            under = c < 0.0
            c[under] += 1.0
            image[under, d] -= 1
            over = c >= 1.0
            c[over] -= 1.0
            image[over, d] += 1
            far = (c < 0.0) | (c >= 1.0)
            if far.any():  # more than one period away: as LAMMPS's remap(), which loops
                shift = np.floor(c[far])
                c[far] -= shift
                image[far, d] += shift.astype(np.int32)
                top = c >= 1.0
                c[top] -= 1.0
                image[top, d] += 1
            np.maximum(c, 0.0, out=c)
        return box.lamda2x(lam), image

    def wrapped(self):
        """(x, image) mapped into [lo, hi) in periodic dimensions, without touching the state."""
        if self.box.triclinic:
            return self._wrapped_triclinic()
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

    def count_lost_by_pbc(self) -> int:
        """Atoms LAMMPS would lose at the next reneighbouring: its pbc() moves an atom by one
        period per periodic dimension only, and the exchange that follows drops an atom still
        outside the box (more than a box length beyond a face, or not finite); thermo then
        stops with "Lost atoms"."""
        box = self.box
        per = [d for d in range(3) if box.periodic[d]]
        if not per or self.natoms == 0:
            return 0
        if box.triclinic:
            c, lo, L = box.x2lamda(self.x), np.zeros(3), np.ones(3)
        else:
            c, lo, L = self.x, np.asarray(box.lo, dtype=np.float64), box.lengths
        out = np.zeros(self.natoms, dtype=bool)
        for d in per:
            u = c[:, d] - lo[d]
            out |= ~((u >= -L[d]) & (u < 2.0 * L[d]))
        return int(out.sum())

    def wrap(self) -> None:
        """Map positions into [lo, hi) in periodic dimensions, updating image flags. With
        fix deform remap v (``box.vremap_bit``) an atom of that group crossing a face takes
        the box's streaming rate with it, as LAMMPS's pbc(): v -= h_rate terms per crossing,
        x then y then z."""
        old = self.image
        self.x, self.image = self.wrapped()
        bit = getattr(self.box, "vremap_bit", 0)
        if bit and self.box.changing and len(old):
            moved = np.flatnonzero(((self.image != old).any(axis=1)) & ((self.mask & bit) != 0))
            if len(moved):
                d = (self.image[moved] - old[moved]).astype(np.float64)
                hr = self.box.h_rate
                v = self.v[moved]
                v[:, 0] -= d[:, 0] * hr[0]
                v[:, 0] -= d[:, 1] * hr[5]
                v[:, 1] -= d[:, 1] * hr[1]
                v[:, 0] -= d[:, 2] * hr[4]
                v[:, 1] -= d[:, 2] * hr[3]
                v[:, 2] -= d[:, 2] * hr[2]
                self.v[moved] = v
