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
from . import box_change, host_langevin
from ..random_mars import _fill_host
from .. import wall_stochastic_math
from ..wallmath import wall_terms
from ..indentmath import indent_host
from ..regionwall import region_wall_host
from ..regionwall_compound import compound_wall_host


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

    def box_dilate(self, state, bit, sc, slot, dims):
        box_change.dilate_host(state, state.in_group(bit), sc.data, slot, dims)

    def box_set(self, state, bit, lo, hi, tilt):
        box_change.set_box_host(state, state.in_group(bit) if bit else None, lo, hi, tilt)

    def box_remap(self, state, bit, sc, slot):
        """FixNH::remap on a triclinic box: the box becomes lo, hi, (yz, xz, xy) =
        sc[slot:slot+9]; atoms of group ``bit`` keep their lamda coordinates."""
        d = sc.data
        box_change.set_box_host(state, state.in_group(bit), d[slot:slot + 3], d[slot + 3:slot + 6],
                                d[slot + 6:slot + 9])

    def box_flip(self, state, flips, tilt):
        """Backend.box_flip on host arrays (box_change.flip_host). The positions kept at the
        last build move with the remap, so the blow-up and displacement checks see only
        the atoms' own motion since then."""
        shift = box_change.flip_host(state, flips, tilt)
        hold = getattr(self, "xhold", None)
        if hold is not None and len(hold) == len(shift):
            hold += shift

    def group_shear_v(self, state, bit, sc, slot, dthalf):
        """nh_v_press's off-diagonal step with omega_dot = sc[slot:slot+6] (Voigt order):
        vx -= dthalf (vy od_xy + vz od_xz), then vy -= dthalf vz od_yz, as LAMMPS orders it."""
        od = sc.data[slot:slot + 6]
        sel = self._sel(state, bit)
        v = state.v
        vx, vy, vz = v[sel, 0], v[sel, 1], v[sel, 2]
        vx = vx + -dthalf * (vy * od[5] + vz * od[4])
        vy = vy + -dthalf * vz * od[3]
        v[sel, 0] = vx
        v[sel, 1] = vy

    def group_add(self, state, bit, which, sc, slot):
        getattr(state, which)[self._sel(state, bit)] += sc.data[slot:slot + 3]

    def group_set(self, state, bit, which, dim, value):
        getattr(state, which)[self._sel(state, bit), dim] = value

    def group_reflect(self, state, bit, dim, hi, coord):
        x = state.x[:, dim]
        past = state.in_group(bit) & ((x > coord) if hi else (x < coord))
        state.x[past, dim] = coord - (x[past] - coord) if hi else coord + (coord - x[past])
        state.v[past, dim] = -state.v[past, dim]

    def group_reflect_stochastic(self, state, slots, nslots, rng, mass, wall):
        """One fix wall/reflect/stochastic wall on the atoms of the id -> stream slot table
        ``slots`` in slot order; ``rng``, ``mass`` (per type) and the wall's parameters are
        float64 Values, ``wall`` = (style, dim, side, params) (wall_stochastic_math).
        Returns 0 or an error code (wall_stochastic_math.ERRORS)."""
        k = slots.data[state.ids] if len(state.ids) else np.zeros(0, dtype=np.int32)
        member = np.flatnonzero(k >= 0)
        order = member[np.argsort(k[member], kind="stable")]
        style, dim, side, p = wall
        fn = wall_stochastic_math.jitted() if self.jit_programs else wall_stochastic_math.reflect_stochastic
        return fn(state.x, state.v, state.types, mass.data, order, rng.data, style, dim, side, p.data)

    def group_remove_rotation(self, state, bit, sc, slot):
        sel = state.in_group(bit)
        omega, xcm = sc.data[slot:slot + 3], sc.data[slot + 3:slot + 6]
        d = state.unwrapped()[sel] - xcm
        state.v[sel] = state.v[sel] - np.cross(omega, d)

    def group_langevin(self, state, bit, rng, slots, nslots, gfactor1, gfactor2, tsqrt, zero, bias=None):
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
        if bias is None:
            fdrag = gamma1[:, None] * state.v[order]
        else:  # LAMMPS's remove_bias, drag and masked kick, restore_bias (v rewritten as LAMMPS)
            b = bias[order]
            u = state.v[order] - b
            fdrag = gamma1[:, None] * u
            fran[u == 0.0] = 0.0
            state.v[order] = u + b
        state.f[order] += fdrag + fran
        if zero and len(order):
            state.f[order] -= fran.sum(axis=0) / len(order)

    # --- langevin2: fix langevin tally and gjf (host_langevin.py) --------------------------
    def group_langevin_gjf_setup(self, state, bit, lv, dtf, gjfa, gjfsib, after):
        host_langevin.gjf_setup(state, bit, lv, dtf, gjfa, gjfsib, after)

    def group_langevin_gjf_start(self, state, bit, lv, gjfa):
        host_langevin.gjf_start(state, bit, lv, gjfa)

    def group_langevin_ext(self, state, bit, rng, slots, nslots, gfactor1, gfactor2, tsqrt, zero, gjf, tables,
                           keep_flangevin, bias=None):
        host_langevin.langevin_ext(state, rng, slots, nslots, gfactor1, gfactor2, tsqrt, zero, gjf, tables,
                                   keep_flangevin, bias=bias)

    def group_langevin_end(self, state, bit, tables, esc, tally, gjf, vfull, dt, dtf, t_period, mode):
        host_langevin.langevin_end(state, bit, tables, esc, tally, gjf, vfull, dt, dtf, t_period, mode)

    # --- fixes14: viscous, gravity, spring, spring/self, recenter, walls ----------------------
    def group_drag(self, state, bit, gamma):
        """f -= gamma[type] v (fix viscous; ``gamma``: Values per type, force/velocity)."""
        sel = self._sel(state, bit)
        state.f[sel] -= gamma.data[state.types[sel]][:, None] * state.v[sel]

    def group_add_mass(self, state, bit, which, sc, slot):
        """``which`` += m[type] sc[slot:slot + 3] (a per-mass force: gravity, spring)."""
        sel = self._sel(state, bit)
        getattr(state, which)[sel] += state.mass[state.types[sel]][:, None] * sc.data[slot:slot + 3]

    def group_translate(self, state, bit, sc, slot):
        """x += sc[slot:slot + 3] (fix recenter)."""
        state.x[self._sel(state, bit)] += sc.data[slot:slot + 3]

    def group_spring_self(self, state, bit, xorig, k, flags, sc, slot):
        """f -= k (x_unwrapped - x0) on the components with flags[d] != 0, x0 = xorig[3 id + d]
        (a per-id table); sc[slot] = 0.5 k sum dx^2 (fix spring/self)."""
        sc.data[slot] = _spring_self_host(state.x, state.image, state.box.lengths, state.f, state.ids,
                                          state.mask, int(bit), xorig.data, float(k),
                                          np.asarray(flags, dtype=np.float64))

    def group_wall(self, state, bit, style, dim, side, coord, coeff, cutoff, sc, slot):
        """One flat wall (mdgpu.wallmath): f[dim] -= side fwall for group atoms within
        ``cutoff`` of ``coord`` (side -1: lo wall, +1: hi wall); sc[slot] = energy,
        sc[slot + 1] = force on the wall, sc[slot + 2] = atoms on or behind it."""
        _wall_host(state.x, state.f, state.mask, int(bit), int(style), int(dim), float(side), float(coord),
                   coeff.data, float(cutoff), sc.data, int(slot))

    # --- devcomp: fix virials (fix_modify virial) and device-reduced computes -----------------
    def group_sum_unwrapped(self, state, bit, sc, slot):
        """sc[slot:slot + 3] = sum of the group's unwrapped positions (fix addforce's virial)."""
        sc.data[slot:slot + 3] = state.unwrapped()[state.in_group(bit)].sum(axis=0)

    def group_wall_virial(self, state, bit, style, dim, side, coord, coeff, cutoff, sc, slot):
        """sc[slot] = sum of fwall delta over the group atoms within the wall's cutoff (LAMMPS's
        v_tally(dim, i, vn) of a flat wall: its virial on component ``dim``)."""
        sc.data[slot] = _wall_virial_host(state.x, state.mask, int(bit), int(style), int(dim), float(side),
                                          float(coord), coeff.data, float(cutoff))

    def group_vacf(self, state, bit, vorig, sc, slot):
        """sc[slot:slot + 4] = sum over the group of v0_d v_d (d = x y z) and of v0 . v, with v0
        the per-id table ``vorig`` (3 id + d)."""
        sel = state.in_group(bit)
        p = vorig.data.reshape(-1, 3)[state.ids[sel]] * state.v[sel]
        sc.data[slot:slot + 4] = (p[:, 0].sum(), p[:, 1].sum(), p[:, 2].sum(), p.sum(axis=1).sum())

    def group_msd(self, state, bit, xorig, sc, shift_slot, slot):
        """sc[slot:slot + 4] = sum over the group of dx_d^2 and |dx|^2, dx = x_unwrapped -
        sc[shift_slot:shift_slot + 3] - x0[id] (x0: the per-id table ``xorig``, 3 id + d)."""
        sel = state.in_group(bit)
        d = state.unwrapped()[sel] - sc.data[shift_slot:shift_slot + 3] - xorig.data.reshape(-1, 3)[state.ids[sel]]
        d2 = d * d
        sc.data[slot:slot + 4] = (d2[:, 0].sum(), d2[:, 1].sum(), d2[:, 2].sum(), d2.sum(axis=1).sum())

    def group_indent(self, state, bit, p, sc, slot):
        """fix indent (mdgpu.indentmath, parameters ``p``): f += the indenter force;
        sc[slot] = energy, sc[slot+1:slot+4] = force on the indenter."""
        indent_host(state.x, state.f, state.mask, int(bit), p.data, sc.data, int(slot))

    def group_region_wall(self, state, bit, q, sc, slot):
        """fix wall/region (mdgpu.regionwall, parameters ``q``): f += the wall force; sc[slot]
        = energy, sc[slot+1:slot+4] = force on the wall, sc[slot+4] = atoms outside."""
        if q.data.ndim == 2:  # a union/intersect region: one row a sub-region (mdgpu.regionwall_compound)
            compound_wall_host(state.x, state.f, state.mask, int(bit), q.data, sc.data, int(slot))
            return
        region_wall_host(state.x, state.f, state.mask, int(bit), q.data, sc.data, int(slot))


@njit(cache=True)
def _spring_self_host(x, image, L, f, ids, mask, bit, xorig, k, flags):
    e = 0.0
    for i in range(x.shape[0]):
        if (mask[i] & bit) == 0:
            continue
        s = 0.0
        for d in range(3):
            if flags[d] != 0.0:
                dx = (x[i, d] + image[i, d] * L[d]) - xorig[3 * ids[i] + d]
                f[i, d] -= k * dx
                s += dx * dx
        e += k * s
    return 0.5 * e


@njit(cache=True)
def _wall_host(x, f, mask, bit, style, dim, side, coord, c, cutoff, out, slot):
    e = 0.0
    fw = 0.0
    on = 0.0
    for i in range(x.shape[0]):
        if (mask[i] & bit) == 0:
            continue
        delta = x[i, dim] - coord if side < 0.0 else coord - x[i, dim]
        if delta >= cutoff:
            continue
        if delta <= 0.0:
            on += 1.0
            continue
        fwall, ei = wall_terms(style, delta, c)
        fwall = side * fwall
        f[i, dim] -= fwall
        e += ei
        fw += fwall
    out[slot] = e
    out[slot + 1] = fw
    out[slot + 2] = on


@njit(cache=True)
def _wall_virial_host(x, mask, bit, style, dim, side, coord, c, cutoff):
    w = 0.0
    for i in range(x.shape[0]):
        if (mask[i] & bit) == 0:
            continue
        delta = x[i, dim] - coord if side < 0.0 else coord - x[i, dim]
        if delta >= cutoff or delta <= 0.0:
            continue
        fwall, ei = wall_terms(style, delta, c)
        w += fwall * delta
    return w
