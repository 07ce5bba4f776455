"""Geometric regions (``region ID block|sphere|cylinder|prism|plane``) in box units; bounds inclusive as
in LAMMPS, ``side out`` inverts membership."""
from __future__ import annotations

import math

import numpy as np


class Region:
    def __init__(self, rid: str, inside: bool = True):
        self.id = rid
        self.inside = inside

    def contains(self, x: np.ndarray) -> np.ndarray:
        inside = self._inside(np.asarray(x, dtype=np.float64).reshape(-1, 3))
        return inside if self.inside else ~inside


class BlockRegion(Region):
    def __init__(self, rid, lo, hi, inside=True):
        super().__init__(rid, inside)
        self.lo = np.asarray(lo, dtype=np.float64)
        self.hi = np.asarray(hi, dtype=np.float64)

    def _inside(self, x):
        return np.all((x >= self.lo) & (x <= self.hi), axis=1)

    @property
    def extent(self):
        return self.lo, self.hi


class SphereRegion(Region):
    def __init__(self, rid, center, radius, inside=True):
        super().__init__(rid, inside)
        self.center = np.asarray(center, dtype=np.float64)
        self.radius = float(radius)

    def _inside(self, x):
        d = x - self.center
        return (d * d).sum(axis=1) <= self.radius * self.radius

    @property
    def extent(self):
        return self.center - self.radius, self.center + self.radius


class CylinderRegion(Region):
    """Axis along ``axis`` (0, 1, 2) through (c1, c2) in the other two dimensions."""

    def __init__(self, rid, axis, c1, c2, radius, lo, hi, inside=True):
        super().__init__(rid, inside)
        self.axis = axis
        self.others = [d for d in range(3) if d != axis]
        self.c = np.array([c1, c2], dtype=np.float64)
        self.radius = float(radius)
        self.lo, self.hi = float(lo), float(hi)

    def _inside(self, x):
        d = x[:, self.others] - self.c
        along = x[:, self.axis]
        return ((d * d).sum(axis=1) <= self.radius * self.radius) & (along >= self.lo) & (along <= self.hi)

    @property
    def extent(self):
        lo = np.empty(3)
        hi = np.empty(3)
        lo[self.axis], hi[self.axis] = self.lo, self.hi
        for k, d in enumerate(self.others):
            lo[d], hi[d] = self.c[k] - self.radius, self.c[k] + self.radius
        return lo, hi


class PrismRegion(Region):
    """``region prism``: the parallelepiped from lo with edge vectors (hi-lo)_x, (xy, ly, 0),
    (xz, yz, lz); a point is inside when its three fractional coordinates are in [0, 1]."""

    def __init__(self, rid, lo, hi, tilt, inside=True):
        super().__init__(rid, inside)
        self.lo = np.asarray(lo, dtype=np.float64)
        self.hi = np.asarray(hi, dtype=np.float64)
        self.xy, self.xz, self.yz = (float(t) for t in tilt)
        h = self.hi - self.lo
        # the inverse of the upper-triangular h, as LAMMPS's RegPrism forms it
        self.hinv = np.array([
            [1.0 / h[0], -self.xy / (h[0] * h[1]), (self.xy * self.yz - self.xz * h[1]) / (h[0] * h[1] * h[2])],
            [0.0, 1.0 / h[1], -self.yz / (h[1] * h[2])],
            [0.0, 0.0, 1.0 / h[2]]])

    def _inside(self, x):
        d = x - self.lo
        H = self.hinv
        a = H[0, 0] * d[:, 0] + H[0, 1] * d[:, 1] + H[0, 2] * d[:, 2]
        b = H[1, 1] * d[:, 1] + H[1, 2] * d[:, 2]
        c = H[2, 2] * d[:, 2]
        return (a >= 0.0) & (a <= 1.0) & (b >= 0.0) & (b <= 1.0) & (c >= 0.0) & (c <= 1.0)

    @property
    def extent(self):
        lo, hi = self.lo.copy(), self.hi.copy()
        lo[0] = min(self.lo[0], self.lo[0] + self.xy, self.lo[0] + self.xz, self.lo[0] + self.xy + self.xz)
        hi[0] = max(self.hi[0], self.hi[0] + self.xy, self.hi[0] + self.xz, self.hi[0] + self.xy + self.xz)
        lo[1] = min(self.lo[1], self.lo[1] + self.yz)
        hi[1] = max(self.hi[1], self.hi[1] + self.yz)
        return lo, hi


class PlaneRegion(Region):
    """``region plane``: the half space on the normal's side of the plane through ``point``
    (on the plane counts as inside); the normal is made a unit vector as LAMMPS's RegPlane."""

    def __init__(self, rid, point, normal, inside=True):
        super().__init__(rid, inside)
        self.point = np.asarray(point, dtype=np.float64)
        n = [float(c) for c in normal]
        rsq = n[0] * n[0] + n[1] * n[1] + n[2] * n[2]
        self.normal = np.array([c / math.sqrt(rsq) for c in n])

    def _inside(self, x):
        p, n = self.point, self.normal
        return (x[:, 0] - p[0]) * n[0] + (x[:, 1] - p[1]) * n[1] + (x[:, 2] - p[2]) * n[2] >= 0.0

    @property
    def extent(self):
        return np.full(3, -np.inf), np.full(3, np.inf)
