"""Reference backend: plain numpy, float64, every periodic image summed directly.

No neighbour list and no skin: forces are always exact for the cutoff, which makes this the
oracle the fast backends are tested against. Cost O(N^2 * images): keep N small.
"""
from __future__ import annotations

import itertools
import math

import numpy as np

from ...errors import MdgpuError
from ..base import Backend, ForceResult, check_resolution
from ..host_groups import HostGroupOps


def pair_terms(rsq, ti, tj, tables):
    """Per pair: f/r (force over distance) and energy from the style's evaluator, zero beyond
    the pair cutoff (the evaluator sees 1 there, so nothing outside can overflow)."""
    inside = rsq < tables.cutsq[ti, tj]
    fpair, e = tables.evaluate(np.where(inside, rsq, 1.0), tables.params(tables.coeff, ti, tj), 1.0)
    return np.where(inside, fpair, 0.0), np.where(inside, e, 0.0)


def image_shifts(L, cut, periodic):
    """All integer image vectors n with |n_d| L_d possibly within the cutoff."""
    ranges = [range(-math.ceil(cut / L[d]), math.ceil(cut / L[d]) + 1) if periodic[d] else range(0, 1)
              for d in range(3)]
    return np.array(list(itertools.product(*ranges)), dtype=np.float64)


def box_shifts(box, cut):
    """Cartesian shifts of every periodic image that can hold a partner within ``cut``. In a
    tilted box the count per dimension follows the fractional reach of the cutoff, for
    atoms inside the box (compute_forces wraps a copy of the positions first)."""
    if not box.triclinic:
        return image_shifts(box.lengths, cut, box.image_periodic) * box.lengths
    reach = box.lamda_cutoff(cut)
    ranges = [range(-math.ceil(reach[d]), math.ceil(reach[d]) + 1) if box.image_periodic[d] else range(0, 1)
              for d in range(3)]
    return box.image_shift(np.array(list(itertools.product(*ranges)), dtype=np.float64))


class ReferenceBackend(HostGroupOps, Backend):
    name = "reference"

    def attach(self, state, tables, skin):
        check_resolution(state.box, skin, self.precision)
        self.tables = tables

    @staticmethod
    def _check_lost(state):
        """LAMMPS's default ``thermo_modify lost error`` for atoms its pbc() cannot map back
        (more than a box length out): such an atom moved more than half the skin, so LAMMPS
        reneighbours and loses it on this step."""
        lost = state.count_lost_by_pbc()
        if lost:
            raise MdgpuError(f"Lost atoms: original {state.natoms} current {state.natoms - lost}")

    def build_neighbors(self, state):
        self._check_lost(state)
        state.wrap()  # no lists: forces are summed over all images every step
        self.xhold = state.x.copy()

    def compute_forces(self, state, energy, virial, peratom=False):
        """Forces into state.f; energy / virial sums when asked; with ``peratom`` also the
        per-atom pair energy and virial (half of each pair to each end, LAMMPS's eatom/vatom)."""
        t = self.tables
        types = state.types
        # A tilted box's image count assumes atoms inside it; forces do not depend on which
        # image of an atom is used, so a wrapped copy serves.
        x = state.wrapped()[0] if state.box.triclinic else state.x
        n = len(x)
        f = np.zeros((n, 3))
        etot = 0.0
        w = np.zeros(6)
        eatom = np.zeros(n) if peratom else None
        vatom = np.zeros((n, 6)) if peratom else None
        shifts = box_shifts(state.box, t.cut_max)
        for i in range(n):
            # Pairs (i, j) with j > i in every image, plus i with its own images (each
            # self pair once: shift and -shift are the same interaction counted from both ends).
            for s in shifts:
                js = np.arange(i, n) if s.any() else np.arange(i + 1, n)
                if len(js) == 0:
                    continue
                d = x[i] - (x[js] + s)
                rsq = (d * d).sum(axis=1)
                fpair, e = pair_terms(rsq, types[i], types[js], t)
                weight = np.where(js == i, 0.5, 1.0)
                fpair = fpair * weight
                fij = d * fpair[:, None]
                f[i] += fij.sum(axis=0)
                np.add.at(f, js, -fij)
                if energy:
                    etot += (e * weight).sum()
                if virial:
                    w[0] += (d[:, 0] * fij[:, 0]).sum()
                    w[1] += (d[:, 1] * fij[:, 1]).sum()
                    w[2] += (d[:, 2] * fij[:, 2]).sum()
                    w[3] += (d[:, 0] * fij[:, 1]).sum()
                    w[4] += (d[:, 0] * fij[:, 2]).sum()
                    w[5] += (d[:, 1] * fij[:, 2]).sum()
                if peratom:
                    # An image of i itself puts both halves on i (its ghost folds back).
                    ew = 0.5 * e * weight
                    eatom[i] += ew.sum()
                    np.add.at(eatom, js, ew)
                    vw = 0.5 * np.stack([d[:, 0] * fij[:, 0], d[:, 1] * fij[:, 1], d[:, 2] * fij[:, 2],
                                         d[:, 0] * fij[:, 1], d[:, 0] * fij[:, 2], d[:, 1] * fij[:, 2]], axis=1)
                    vatom[i] += vw.sum(axis=0)
                    np.add.at(vatom, js, vw)
        state.f[:] = f
        self._virial = w.copy()
        finite = bool(np.isfinite(f).all() and np.isfinite(x).all())
        return ForceResult(etot if energy else None, w if virial else None, finite=finite,
                           eatom=eatom, vatom=vatom)

    def initial_integrate(self, state, dtv, dtf, bit=1):
        sel = state.in_group(bit)
        dtfm = dtf / state.per_atom_mass()[sel]
        state.v[sel] += dtfm[:, None] * state.f[sel]
        state.x[sel] += dtv * state.v[sel]

    def final_integrate(self, state, dtf, bit=1):
        sel = state.in_group(bit)
        dtfm = dtf / state.per_atom_mass()[sel]
        state.v[sel] += dtfm[:, None] * state.f[sel]

    def virial_into(self, state, sc, slot):
        sc.data[slot:slot + 6] = self._virial

    def closest_pair(self, state):
        x = state.x
        n = len(x)
        best, bi, bj = np.inf, -1, -1
        if state.box.triclinic:
            x = state.wrapped()[0]
        for s in box_shifts(state.box, self.tables.cut_max):
            for i in range(n):
                js = np.arange(i, n) if s.any() else np.arange(i + 1, n)
                if len(js):
                    d = x[i] - (x[js] + s)
                    rsq = (d * d).sum(axis=1)
                    k = int(np.argmin(rsq))
                    if rsq[k] < best:
                        best, bi, bj = float(rsq[k]), i, int(js[k])
        return best, bi, bj

    def moved_too_far(self, state, half_skin):
        # Forces need no rebuilds; a box with non-periodic faces does (shrink-wrap, lost atoms),
        # so those follow LAMMPS's displacement rule like the other backends.
        self._check_lost(state)
        if all(state.box.periodic) or len(self.xhold) != state.natoms:
            return False
        d = state.x - self.xhold
        return bool(((d * d).sum(axis=1) > half_skin * half_skin).any())
