"""Group primitives on host arrays (numpy), shared by the reference and cpu backends.

``jit_programs``: the cpu backend runs scalar programs jitted (njit, on-disk cached); the
reference backend calls them as plain Python, the oracle for both jitted forms.
Random numbers for fix langevin come from :func:`mdgpu.random_mars.ranmars_fill`.
"""
from __future__ import annotations

import functools

import numpy as np
from numba import njit

from .. import groupmath
from ..random_mars import _fill_host


@functools.lru_cache(maxsize=None)
def _jitted(program):
    return njit(cache=True)(program)


class HostGroupOps:
    jit_programs = False

    def group_reduce(self, state, bit, quantity, sc, slot, center=-1):
        sel = state.in_group(bit)
        c = sc.data[center:center + 3] if center >= 0 else None
        vals = groupmath.group_sums(state, sel, quantity, c)
        sc.data[slot:slot + len(vals)] = vals

    def scalar_program(self, program, sc, a=0.0, b=0.0):
        fn = _jitted(program) if self.jit_programs else program
        fn(sc.data, float(a), float(b))

    @staticmethod
    def _sel(state, bit):
        sel = state.in_group(bit)
        return slice(None) if sel.all() else sel

    def group_scale_v(self, state, bit, sc, slot):
        sel = self._sel(state, bit)
        state.v[sel] *= sc.data[slot]

    def group_scale_v3(self, state, bit, sc, slot):
        sel = self._sel(state, bit)
        state.v[sel] *= sc.data[slot:slot + 3]

    def group_add(self, state, bit, which, sc, slot):
        getattr(state, which)[self._sel(state, bit)] += sc.data[slot:slot + 3]

    def group_set(self, state, bit, which, dim, value):
        getattr(state, which)[self._sel(state, bit), dim] = value

    def group_reflect(self, state, bit, dim, hi, coord):
        x = state.x[:, dim]
        past = state.in_group(bit) & ((x > coord) if hi else (x < coord))
        state.x[past, dim] = coord - (x[past] - coord) if hi else coord + (coord - x[past])
        state.v[past, dim] = -state.v[past, dim]

    def group_remove_rotation(self, state, bit, sc, slot):
        sel = state.in_group(bit)
        omega, xcm = sc.data[slot:slot + 3], sc.data[slot + 3:slot + 6]
        d = state.unwrapped()[sel] - xcm
        state.v[sel] = state.v[sel] - np.cross(omega, d)

    def group_langevin(self, state, bit, rng, slots, nslots, gfactor1, gfactor2, tsqrt, zero):
        table = slots.data
        ids = state.ids
        k = table[ids] if len(ids) else np.zeros(0, dtype=np.int32)
        member = np.flatnonzero(k >= 0)
        # Storage indices in stream order, so the random forces and their mean are formed in
        # the order LAMMPS draws them.
        order = member[np.argsort(k[member], kind="stable")]
        rnd = np.empty(3 * nslots)
        _fill_host(rng.data, rnd, 3 * nslots)
        types = state.types[order]
        gamma1 = gfactor1.data[types]
        gamma2 = gfactor2.data[types] * tsqrt
        fran = gamma2[:, None] * (rnd.reshape(-1, 3)[k[order]] - 0.5)
        fdrag = gamma1[:, None] * state.v[order]
        state.f[order] += fdrag + fran
        if zero and len(order):
            state.f[order] -= fran.sum(axis=0) / len(order)
