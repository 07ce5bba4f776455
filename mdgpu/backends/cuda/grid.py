"""Host-side geometry of the device cell grid and of the periodic image shifts.

Cells have side >= the list cutoff (rc + skin), so the neighbours of an atom lie in its own
cell and the cells within ``reach`` (1 unless the box is shorter than the cutoff) on each
side: the 27-cell stencil. Stencil cells are addressed in *unwrapped* cell coordinates
u = c + d; the stored cell is u mod nc and the image shift is floor(u / nc) box lengths. Every
periodic image of every atom lies in exactly one unwrapped cell, so this enumerates each
(atom, image) pair once with no minimum-image convention: a box with fewer than three cells
per side (even one shorter than the cutoff) is handled like any other.

A list entry packs the neighbour index and its image: ``(j << bits) | code`` with
code = (sx + S) + B (sy + S) + B^2 (sz + S), B = 2 S + 1, S the largest |shift|.

A changing box (a barostat, fix deform) keeps one ``DeviceGrid`` as the host's mirror while
the device re-grids at every list build (regrid.py): the cells per side may then range up to
a capacity (``capacity``: the cell arrays are allocated for it), and the image codes are sized
for a box that shrinks between host syncs (``shift_need`` passed as ``smax_min``), so neither
the cell arrays nor the codes change between syncs.
"""
from __future__ import annotations

import math

import numpy as np

SAFETY = 1.0 + 1e-9


class DeviceGrid:
    def __init__(self, lo, L, cut, periodic=(True, True, True), h=None, smax_min=0):
        """``cut``: the list cutoff, or per dimension its reach in the binned coordinates; a
        triclinic box is binned in fractional coordinates (lo 0, L 1) and ``h`` (LAMMPS's
        lx ly lz yz xz xy) turns image codes into shifts. ``smax_min``: image codes for at
        least this largest |shift| (a box that may shrink before the host sees it again)."""
        self.lo = np.asarray(lo, dtype=np.float64)
        self.L = np.asarray(L, dtype=np.float64)
        self.h = None if h is None else np.asarray(h, dtype=np.float64)
        self.periodic = tuple(bool(p) for p in periodic)
        c = np.broadcast_to(np.asarray(cut, dtype=np.float64) * SAFETY, (3,))
        self.nc = np.maximum(1, np.floor(self.L / c)).astype(np.int64)
        self.size = self.L / self.nc
        self.reach = np.array([math.ceil(cd / s) for cd, s in zip(c, self.size)], dtype=np.int64)
        self.ncells = int(np.prod(self.nc))
        # Largest |shift| over the stencil: u ranges over [-reach, nc - 1 + reach].
        smax = 0
        for d in range(3):
            if self.periodic[d]:
                r, n = int(self.reach[d]), int(self.nc[d])
                smax = max(smax, -((-r) // n), (n - 1 + r) // n)
        self.smax = max(smax, int(smax_min))
        self.base = 2 * self.smax + 1
        self.ncodes = self.base ** 3
        self.bits = max(1, math.ceil(math.log2(self.ncodes)))
        if self.bits > 12:
            raise ValueError("box far shorter than the cutoff: too many periodic images per atom")

    def follow(self, nc, reach, L=None):
        """The host mirror takes the cells per side and the reach the device chose (a
        changing box's re-grid at a build) and the binned lengths ``L`` (default: those it
        has; a triclinic grid's stay 1); image codes and their table stay."""
        if L is not None:
            self.L = np.asarray(L, dtype=np.float64).copy()
        self.nc = np.asarray(nc, dtype=np.int64).copy()
        self.reach = np.asarray(reach, dtype=np.int64).copy()
        self.size = self.L / self.nc
        self.ncells = int(np.prod(self.nc))

    def max_atoms(self) -> int:
        """Largest atom index an int32 list entry can hold with this many image bits."""
        return 1 << (31 - self.bits)

    def shift_table(self, dtype) -> np.ndarray:
        """(3, ncodes) shift vectors (distance units) by image code: shift * L as the cpu
        backend's ghosts form it (integer times length), so positions round identically."""
        S, B = self.smax, self.base
        tab = np.zeros((3, self.ncodes), dtype=np.float64)
        for code in range(self.ncodes):
            s = (code % B - S, (code // B) % B - S, code // (B * B) - S)
            if self.h is not None:  # the cpu backend's triclinic ghost shift, same order
                h, f = self.h, [np.float64(v) for v in s]
                tab[0, code] = f[0] * h[0] + f[1] * h[5] + f[2] * h[4]
                tab[1, code] = f[1] * h[1] + f[2] * h[3]
                tab[2, code] = f[2] * h[2]
                continue
            for d in range(3):
                tab[d, code] = np.float64(s[d]) * self.L[d]
        return tab.astype(dtype)

    def int_params(self):
        """(ncx, ncy, ncz, rx, ry, rz, px, py, pz) as int64 kernel arguments."""
        return tuple(int(v) for v in (*self.nc, *self.reach, *self.periodic))


def capacity(L, cut, nc, grow) -> np.ndarray:
    """Cells per side the cell arrays are allocated for: those of the lengths ``L`` grown by
    ``grow`` (``cut`` the list cutoff or its per-dimension reach, as DeviceGrid takes it),
    never fewer than ``nc`` (the grid now)."""
    c = np.broadcast_to(np.asarray(cut, dtype=np.float64) * SAFETY, (3,))
    big = np.maximum(1, np.floor(np.asarray(L, dtype=np.float64) * grow / c)).astype(np.int64)
    return np.maximum(big, nc).astype(np.int64)


def shift_need(L, cut, periodic) -> int:
    """The largest |image shift| the stencil of an exact grid (cells >= the cutoff) needs for
    the lengths ``L``: 1, or more where a periodic length is shorter than the cutoff (one cell
    whose stencil reaches ceil(cut / L) images)."""
    c = np.broadcast_to(np.asarray(cut, dtype=np.float64) * SAFETY, (3,))
    need = 1
    for d in range(3):
        if periodic[d]:
            need = max(need, math.ceil(c[d] / float(L[d])))
    return need
