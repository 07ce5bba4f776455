"""Geometric regions (``region ID block|sphere|cylinder|prism|plane|cone|ellipsoid|union|intersect``)
in box units; bounds inclusive as in LAMMPS, ``side out`` inverts membership."""
from __future__ import annotations

import math

import numpy as np

from ..errors import MdgpuError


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


class ConeRegion(Region):
    """``region cone``: axis along ``axis`` through (c1, c2) in the other two dimensions, radius
    radlo at lo to radhi at hi (linear), as LAMMPS's RegCone (its operation order)."""

    def __init__(self, rid, axis, c1, c2, radlo, radhi, lo, hi, inside=True):
        super().__init__(rid, inside)
        self.axis = axis
        self.others = [d for d in range(3) if d != axis]
        self.c = np.array([c1, c2], dtype=np.float64)
        self.radlo, self.radhi = float(radlo), float(radhi)
        self.lo, self.hi = float(lo), float(hi)

    def _inside(self, x):
        d1 = x[:, self.others[0]] - self.c[0]
        d2 = x[:, self.others[1]] - self.c[1]
        along = x[:, self.axis]
        radius = self.radlo + (along - self.lo) * (self.radhi - self.radlo) / (self.hi - self.lo)
        return (np.sqrt(d1 * d1 + d2 * d2) <= radius) & (along >= self.lo) & (along <= self.hi)

    @property
    def extent(self):
        rmax = max(self.radlo, self.radhi)
        lo = np.empty(3)
        hi = np.empty(3)
        lo[self.axis], hi[self.axis] = self.lo, self.hi
        for k, d in enumerate(self.others):
            lo[d], hi[d] = self.c[k] - rmax, self.c[k] + rmax
        return lo, hi


class EllipsoidRegion(Region):
    """``region ellipsoid``: semi-axes (a, b, c) along x, y, z about ``center``; in 2-D the
    ellipse in the xy plane (z ignored), as LAMMPS's RegEllipsoid."""

    def __init__(self, rid, center, axes, dimension=3, inside=True):
        super().__init__(rid, inside)
        self.center = np.asarray(center, dtype=np.float64)
        self.a, self.b, self.c = (float(v) for v in axes)
        self.dimension = dimension

    def _inside(self, x):
        a, b, c = self.a, self.b, self.c
        xc, yc, zc = self.center
        if self.dimension == 3:
            dx = b * c * (x[:, 0] - xc)
            dy = a * c * (x[:, 1] - yc)
            dz = a * b * (x[:, 2] - zc)
            return dx * dx + dy * dy + dz * dz <= a * a * b * b * c * c
        dx = b * (x[:, 0] - xc)
        dy = a * (x[:, 1] - yc)
        return dx * dx + dy * dy <= a * a * b * b

    @property
    def extent(self):
        half = np.array([self.a, self.b, self.c])
        return self.center - half, self.center + half


def bbox(region):
    """LAMMPS's bounding box of a region (its extent when it has one: side in and finite
    for the shapes, the union/intersect rules for those), else None."""
    if isinstance(region, CompoundRegion):
        return region.bbox()
    if not region.inside or isinstance(region, PlaneRegion):
        return None
    return region.extent


class CompoundRegion(Region):
    """``region union|intersect N id1 id2 ...``: a point is inside when it matches any (union) or
    every (intersect) sub-region, each with its own side. The sub-regions are looked up by ID at
    each use, as LAMMPS's init re-finds them (a deleted one is its error)."""

    def __init__(self, rid, kind, ids, regions, inside=True):
        super().__init__(rid, inside)
        self.kind, self.ids, self._regions = kind, list(ids), regions

    @property
    def subs(self):
        out = []
        for sid in self.ids:
            if sid not in self._regions:
                raise MdgpuError(f"Region {self.kind} region {sid} does not exist")
            out.append(self._regions[sid])
        return out

    def _inside(self, x):
        hits = [sub.contains(x) for sub in self.subs]
        return np.any(hits, axis=0) if self.kind == "union" else np.all(hits, axis=0)

    def bbox(self):
        """Union: the hull of the sub-regions' boxes when every one has a box; intersect: the
        overlap of those that have one; none for side out (LAMMPS's bboxflag rules)."""
        if not self.inside:
            return None
        boxes = [bbox(sub) for sub in self.subs]
        if self.kind == "union":
            if any(b is None for b in boxes):
                return None
            return np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)
        boxes = [b for b in boxes if b is not None]
        if not boxes:
            return None
        return np.max([b[0] for b in boxes], axis=0), np.min([b[1] for b in boxes], axis=0)

    @property
    def extent(self):
        box = self.bbox()
        return box if box is not None else (np.full(3, -np.inf), np.full(3, np.inf))
