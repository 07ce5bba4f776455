"""``lattice`` and the lattice points ``create_atoms`` fills, with LAMMPS's conventions.

A lattice maps lattice coordinates to box coordinates as LAMMPS does:
box = R * (scale * P * latt) + origin * (xlattice, ylattice, zlattice), with P the primitive
vectors a1 a2 a3 as columns and R the normalised ``orient`` vectors as rows. In ``lj`` units
the lattice argument is the reduced number density rho* and scale = (nbasis / (V_P rho*))^(1/dim);
in every other unit style it is the lattice constant. The spacings (xlattice, ...) are the
extent of the rotated unit cell's bounding box unless ``spacing`` gives them (times scale).
Style ``none`` (LAMMPS's default, ``none 1.0``) only gives spacings: no atoms on it.

The arithmetic follows LAMMPS's operation order so that created positions match bit for bit.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import MdgpuError, NotSupportedError
from ..parse import finite, integer

BASIS = {
    "sc": [(0.0, 0.0, 0.0)],
    "bcc": [(0.0, 0.0, 0.0), (0.5, 0.5, 0.5)],
    "fcc": [(0.0, 0.0, 0.0), (0.5, 0.5, 0.0), (0.5, 0.0, 0.5), (0.0, 0.5, 0.5)],
    "hcp": [(0.0, 0.0, 0.0), (0.5, 0.5, 0.0), (0.5, 5.0 / 6.0, 0.5), (0.0, 1.0 / 3.0, 0.5)],
    "diamond": [(0.0, 0.0, 0.0), (0.0, 0.5, 0.5), (0.5, 0.0, 0.5), (0.5, 0.5, 0.0),
                (0.25, 0.25, 0.25), (0.25, 0.75, 0.75), (0.75, 0.25, 0.75), (0.75, 0.75, 0.25)],
    "sq": [(0.0, 0.0, 0.0)],
    "sq2": [(0.0, 0.0, 0.0), (0.5, 0.5, 0.0)],
    "hex": [(0.0, 0.0, 0.0), (0.5, 0.5, 0.0)],
    "custom": [],
}
STYLES_3D = ("sc", "bcc", "fcc", "hcp", "diamond")
STYLES_2D = ("sq", "sq2", "hex")
USAGE = "lattice none|sc|bcc|fcc|hcp|diamond|sq|sq2|hex|custom SCALE [keyword values ...]"


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


class Lattice:
    """A lattice as LAMMPS's ``lattice`` command defines it (see module docstring).

    ``spacing``: (xlattice, ylattice, zlattice) in distance units, what ``units lattice``
    multiplies by. ``basis``: fractional basis positions (nbasis x 3)."""

    def __init__(self, style="none", scale=1.0, *, dimension=3, lj=True, origin=(0.0, 0.0, 0.0),
                 orient=((1, 0, 0), (0, 1, 0), (0, 0, 1)), spacing=None, a=None, basis=()):
        if style not in BASIS and style != "none":
            raise MdgpuError(f"unknown lattice style {style}")
        if not scale > 0.0:
            raise MdgpuError(f"lattice scale must be positive, got {scale:g}")
        self.style = style
        if style == "none":
            self.basis = np.zeros((0, 3))
            self.xlattice = self.ylattice = self.zlattice = float(scale)
            self.scale = float(scale)
            self.origin = (0.0, 0.0, 0.0)
            return
        if dimension == 2 and style in STYLES_3D:
            raise MdgpuError(f"lattice style {style} is incompatible with a 2-d simulation")
        if dimension == 3 and style in STYLES_2D:
            raise MdgpuError(f"lattice style {style} is incompatible with a 3-d simulation")
        self.basis = np.array(BASIS[style] + list(basis), dtype=np.float64).reshape(-1, 3)
        self.origin = tuple(float(o) for o in origin)
        self.orient = tuple(tuple(int(c) for c in o) for o in orient)
        if a is None:
            a = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
            if style in ("hex", "hcp"):
                a[1][1] = math.sqrt(3.0)
            if style == "hcp":
                a[2][2] = math.sqrt(8.0 / 3.0)
        a1, a2, a3 = (tuple(float(c) for c in v) for v in a)
        self._check(dimension, a1, a2, a3, spacing)
        if lj:
            volume = abs(_dot(a1, _cross(a2, a3)))
            scale = (len(self.basis) / volume / scale) ** (1.0 / dimension)
        self.scale = float(scale)
        # primitive vectors as columns; orient vectors normalised as rows
        self.primitive = np.array([a1, a2, a3], dtype=np.float64).T
        rows = []
        for o in self.orient:
            length = math.sqrt(float(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]))
            if length == 0.0:
                raise MdgpuError("lattice orient vector has zero length")
            rows.append([o[0] / length, o[1] / length, o[2] / length])
        self.rotaterow = np.array(rows)
        if spacing is None:
            # extent of the unit cell's corners in box space, before the origin shift
            self.xlattice = self.ylattice = self.zlattice = 0.0
            corners = np.array([(i, j, k) for k in (0.0, 1.0) for j in (0.0, 1.0) for i in (0.0, 1.0)])
            box = self.lattice2box(corners)
            ext = box.max(axis=0) - box.min(axis=0)
            self.xlattice, self.ylattice, self.zlattice = (float(e) for e in ext)
        else:
            self.xlattice, self.ylattice, self.zlattice = (float(s) * self.scale for s in spacing)

    def _check(self, dimension, a1, a2, a3, spacing):
        if len(self.basis) == 0:
            raise MdgpuError("the lattice has no basis atoms (lattice custom needs basis keywords)")
        ox, oy, oz = self.orient
        if _dot(ox, oy) or _dot(oy, oz) or _dot(ox, oz):
            raise MdgpuError("lattice orient vectors are not orthogonal")
        if _dot(_cross(ox, oy), oz) <= 0:
            raise MdgpuError("lattice orient vectors are not right-handed")
        for u, v in ((a1, a2), (a2, a3), (a1, a3)):
            c = _cross(u, v)
            if math.sqrt(_dot(c, c)) == 0.0:
                raise MdgpuError("lattice primitive vectors are collinear")
        if dimension == 2:
            if self.origin[2] != 0.0:
                raise MdgpuError("lattice origin z must be 0.0 in a 2-d simulation")
            if a1[2] != 0.0 or a2[2] != 0.0 or a3[0] != 0.0 or a3[1] != 0.0:
                raise MdgpuError("lattice a1/a2/a3 vectors are not compatible with a 2-d simulation")
            if ox[2] != 0 or oy[2] != 0 or oz[0] != 0 or oz[1] != 0:
                raise MdgpuError("lattice orient vectors are not compatible with a 2-d simulation")
            if np.any(self.basis[:, 2] != 0.0):
                raise MdgpuError("lattice basis z coordinates must be 0.0 in a 2-d simulation")
        if spacing is not None and min(spacing) <= 0.0:
            raise MdgpuError("lattice spacings must be positive")

    @classmethod
    def from_args(cls, args, dimension=3, lj=True):
        """Parse the ``lattice`` command's arguments (LAMMPS's keywords and checks)."""
        if len(args) < 1:
            raise MdgpuError(f"missing arguments (usage: {USAGE})")
        style = args[0]
        if style not in BASIS and style != "none":
            raise MdgpuError(f"unknown lattice style {style}")
        if style == "none":
            if len(args) != 2:
                raise MdgpuError("lattice none takes one value (the spacing)")
            value = finite(args[1], "lattice spacing")
            if value <= 0.0:
                raise MdgpuError(f"lattice none spacing must be positive, got {args[1]}")
            return cls("none", value)
        if dimension == 2 and style in STYLES_3D:
            raise MdgpuError(f"lattice style {style} is incompatible with a 2-d simulation")
        if dimension == 3 and style in STYLES_2D:
            raise MdgpuError(f"lattice style {style} is incompatible with a 3-d simulation")
        if len(args) < 2:
            raise MdgpuError(f"missing arguments (usage: {USAGE})")
        scale = finite(args[1], "lattice scale")
        if scale <= 0.0:
            raise MdgpuError(f"lattice {style} scale must be positive, got {args[1]}")
        kw = {"origin": (0.0, 0.0, 0.0), "spacing": None, "basis": []}
        orient = [(1, 0, 0), (0, 1, 0), (0, 0, 1)]
        a = None
        k = 2
        while k < len(args):
            key = args[k]
            if key == "triclinic/general":
                raise NotSupportedError("lattice keyword triclinic/general is not supported by mdgpu")
            need = {"origin": 4, "orient": 5, "spacing": 4, "a1": 4, "a2": 4, "a3": 4, "basis": 4}.get(key)
            if need is None:
                raise MdgpuError(f"unknown lattice keyword {key}")
            if k + need > len(args):
                raise MdgpuError(f"missing values for lattice keyword {key}")
            vals = args[k + 1:k + need]
            if key == "origin":
                o = tuple(finite(v, "lattice origin") for v in vals)
                for c in o:
                    if not 0.0 <= c < 1.0:
                        raise MdgpuError(f"lattice origin must be in [0, 1), got {c:g}")
                kw["origin"] = o
            elif key == "orient":
                if vals[0] not in ("x", "y", "z"):
                    raise MdgpuError(f"lattice orient takes x, y or z, got {vals[0]!r}")
                orient["xyz".index(vals[0])] = tuple(integer(v, "lattice orient") for v in vals[1:])
            elif key == "spacing":
                kw["spacing"] = tuple(finite(v, "lattice spacing") for v in vals)
            elif style != "custom":
                raise MdgpuError(f"lattice keyword {key} is only allowed with style custom")
            elif key == "basis":
                b = tuple(finite(v, "lattice basis") for v in vals)
                for c in b:
                    if not 0.0 <= c < 1.0:
                        raise MdgpuError(f"lattice basis coordinates must be in [0, 1), got {c:g}")
                kw["basis"].append(b)
            else:
                if a is None:
                    a = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
                a[int(key[1]) - 1] = [finite(v, f"lattice {key}") for v in vals]
            k += need
        return cls(style, scale, dimension=dimension, lj=lj, orient=orient, a=a, **kw)

    @property
    def spacing(self) -> np.ndarray:
        return np.array([self.xlattice, self.ylattice, self.zlattice])

    @property
    def a(self) -> float:
        """The x spacing (the cubic lattice constant for sc/bcc/fcc without orient)."""
        return self.xlattice

    def lattice2box(self, p: np.ndarray) -> np.ndarray:
        """Lattice coordinates (n x 3) to box coordinates, in LAMMPS's operation order."""
        P, R = self.primitive, self.rotaterow
        x, y, z = p[:, 0], p[:, 1], p[:, 2]
        x1 = (P[0, 0] * x + P[0, 1] * y + P[0, 2] * z) * self.scale
        y1 = (P[1, 0] * x + P[1, 1] * y + P[1, 2] * z) * self.scale
        z1 = (P[2, 0] * x + P[2, 1] * y + P[2, 2] * z) * self.scale
        out = np.empty_like(p, dtype=np.float64)
        out[:, 0] = (R[0, 0] * x1 + R[0, 1] * y1 + R[0, 2] * z1) + self.xlattice * self.origin[0]
        out[:, 1] = (R[1, 0] * x1 + R[1, 1] * y1 + R[1, 2] * z1) + self.ylattice * self.origin[1]
        out[:, 2] = (R[2, 0] * x1 + R[2, 1] * y1 + R[2, 2] * z1) + self.zlattice * self.origin[2]
        return out

    def box2lattice(self, p: np.ndarray) -> np.ndarray:
        """Box coordinates (n x 3) to lattice coordinates (the inverse map)."""
        q = np.asarray(p, dtype=np.float64) - self.spacing * np.array(self.origin)
        r = q @ self.rotaterow  # R^T applied to each point (R is orthonormal)
        return np.linalg.solve(self.primitive, (r / self.scale).T).T

    def count_in(self, lo: np.ndarray, hi: np.ndarray) -> float:
        """Candidate points :meth:`points_in` would make for ``[lo, hi]`` (a float: the count
        may exceed any integer), without making them."""
        lo_f, hi_f = self._cell_range(lo, hi)
        return float(np.prod(hi_f - lo_f + 1.0)) * len(self.basis)

    def _cell_range(self, lo, hi):
        """(first, last) lattice cell per dimension, as floats, covering the box [lo, hi]."""
        if self.style == "none":
            raise MdgpuError("cannot create atoms with an undefined lattice (lattice none)")
        corners = np.array([(lo[0] if i == 0 else hi[0], lo[1] if j == 0 else hi[1], lo[2] if k == 0 else hi[2])
                            for k in (0, 1) for j in (0, 1) for i in (0, 1)], dtype=np.float64)
        lat = self.box2lattice(corners)
        # one extra cell each side: the inverse map may round either way
        lo_f = np.floor(lat.min(axis=0)) - 1.0
        hi_f = np.floor(lat.max(axis=0)) + 1.0
        return lo_f, hi_f

    def points_in(self, lo: np.ndarray, hi: np.ndarray):
        """Lattice points covering the box ``[lo, hi]`` (a superset), in LAMMPS's creation
        order (cells with z slowest, then y, x, basis fastest). Returns (positions, basis index)."""
        lo_f, hi_f = self._cell_range(lo, hi)
        npoints = float(np.prod(hi_f - lo_f + 1.0)) * len(self.basis)  # floats: may exceed any integer
        if not npoints <= 1e9:  # also catches nan
            raise MdgpuError(f"the region spans {npoints:.3g} lattice points, more than mdgpu can create (1e9)")
        lo_i, hi_i = lo_f.astype(np.int64), hi_f.astype(np.int64)
        ranges = [np.arange(lo_i[d], hi_i[d] + 1, dtype=np.float64) for d in range(3)]
        k, j, i = np.meshgrid(ranges[2], ranges[1], ranges[0], indexing="ij")
        cells = np.stack([i.ravel(), j.ravel(), k.ravel()], axis=1)
        nb = len(self.basis)
        frac = (cells[:, None, :] + self.basis[None, :, :]).reshape(-1, 3)
        pos = self.lattice2box(frac)
        bidx = np.tile(np.arange(nb), len(cells))
        return pos, bidx
