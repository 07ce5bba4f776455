"""``fix ID GROUP viscosity N vdim pdim Nbin [swap Nswap] [vtarget V|INF]``: Muller-Plathe
momentum swaps (LAMMPS's fix viscosity). Every N steps (end_of_step) the box is cut into Nbin
slabs along pdim; in the bottom slab the group atoms with v_vdim >= 0 closest to +vtarget, in
the slab just above half height those with v_vdim <= 0 closest to -vtarget (default: the
largest |v_vdim|), are paired in rank order, and each pair reflects its vdim velocities about
their centre-of-mass velocity (exact for any masses). f_ID: the cumulative vdim momentum moved
(mass*velocity units, intensive), readable every N steps.

Host fix: on cuda the state is synced to the host and back every N steps (see
``mdgpu.fix._mp_swap``); the rows equal the cpu backend's. Equal distances to the target
(with vtarget INF the distances are rounded to a unit of 1e10's last place, ~2e-6) are ranked
in storage order as LAMMPS ranks them in its own storage order, so such a tie may pick
another atom than LAMMPS; a distance that rounds to exactly 1e10 (|v| < ~1e-6) is LAMMPS's
empty slot and stops the swaps of that step, as in LAMMPS.
"""
from __future__ import annotations

import numpy as np

from .. import parse
from ..errors import MdgpuError
from ..styles import fix_style
from . import _mp_swap as mp
from .base import Fix

ILLEGAL = "Illegal fix viscosity command"
DIMS = {"x": 0, "y": 1, "z": 2}


@fix_style("viscosity")
class FixViscosity(Fix):
    scalar_flag = True
    extscalar = False

    def __init__(self, fix_id, group, bit, nevery, vdim, pdim, nbin, nswap=1, vtarget=mp.BIG):
        super().__init__(fix_id, group, bit)
        self.nevery = self.global_freq = nevery
        self.vdim, self.pdim, self.nbin, self.nswap, self.vtarget = vdim, pdim, nbin, nswap, vtarget
        self.p_exchange = 0.0

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        if len(args) < 4:
            raise MdgpuError(ILLEGAL)
        nevery = parse.integer(args[0])
        if nevery <= 0 or args[1] not in DIMS or args[2] not in DIMS:
            raise MdgpuError(ILLEGAL)
        nbin = parse.integer(args[3])
        if nbin % 2 or nbin <= 2:
            raise MdgpuError(ILLEGAL)
        nswap, vtarget, k = 1, mp.BIG, 4
        while k < len(args):
            if args[k] not in ("swap", "vtarget") or k + 2 > len(args):
                raise MdgpuError(ILLEGAL)
            if args[k] == "swap":
                nswap = parse.integer(args[k + 1])
                if nswap <= 0:
                    raise MdgpuError("Fix viscosity swap value must be positive")
            else:
                vtarget = mp.BIG if args[k + 1] == "INF" else parse.number(args[k + 1])
                if vtarget <= 0.0:
                    raise MdgpuError("Fix viscosity vtarget value must be positive")
            k += 2
        return cls(fix_id, group, bit, nevery, DIMS[args[1]], DIMS[args[2]], nbin, nswap, vtarget)

    def end_of_step(self, sim):
        st, be = sim.state, sim.backend
        be.sync_to_host(st)
        lo_lo, lo_hi, hi_lo, hi_hi = mp.slab_bounds(st.box, self.pdim, self.nbin)
        c = mp.slab_coordinate(st, self.pdim)
        member = st.in_group(self.bit)
        m = st.per_atom_mass()
        v = st.v
        u = v[:, self.vdim]
        pos, dpos = mp.ranked(np.abs(u - self.vtarget), member & (c >= lo_lo) & (c < lo_hi) & (u >= 0.0),
                              self.nswap)
        neg, dneg = mp.ranked(np.abs(u + self.vtarget), member & (c >= hi_lo) & (c < hi_hi) & (u <= 0.0),
                              self.nswap)
        pswap, d, swapped = 0.0, self.vdim, False
        for ip, ineg, ap, an in zip(pos, neg, dpos, dneg):
            if ap == mp.BIG or an == mp.BIG:  # LAMMPS's empty slot: this and later pairs skip
                break
            vr, mr = v[ip, d], m[ip]
            vs, ms = v[ineg, d], m[ineg]
            vcm = (ms * vs + mr * vr) / (ms + mr)
            v[ineg, d] = 2.0 * vcm - vs
            v[ip, d] = 2.0 * vcm - vr
            pswap += mr * (vcm - vr) - ms * (vcm - vs)
            swapped = True
        self.p_exchange += pswap
        if swapped:
            be.sync_from_host(st)

    def compute_scalar(self, sim=None):
        return self.p_exchange
