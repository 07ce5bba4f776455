"""``fix ID GROUP thermal/conductivity N edim Nbin [swap Nswap]``: Muller-Plathe kinetic-energy
swaps (LAMMPS's fix thermal/conductivity). Every N steps (end_of_step) the box is cut into
Nbin slabs along edim; the Nswap hottest group atoms of the bottom slab and the Nswap coldest
of the slab just above half height are paired in rank order and each pair exchanges its
kinetic energy through a reflection of both velocities about the pair's centre-of-mass
velocity (exact for any masses). f_ID: the cumulative kinetic energy moved from the cold
slab to the hot one (energy units, intensive: not normalised), readable every N steps.

Host fix: on cuda the state is synced to the host and back every N steps (see
``mdgpu.fix._mp_swap``); the rows equal the cpu backend's. Equal kinetic energies are ranked
in storage order as LAMMPS ranks them in its own storage order, so an exact tie (which random
velocities make improbable) may pick another atom than LAMMPS.
"""
from __future__ import annotations

import numpy as np

from .. import parse
from ..errors import MdgpuError
from ..styles import fix_style
from . import _mp_swap as mp
from .base import Fix

ILLEGAL = "Illegal fix thermal/conductivity command"
DIMS = {"x": 0, "y": 1, "z": 2}


@fix_style("thermal/conductivity")
class FixThermalConductivity(Fix):
    scalar_flag = True
    extscalar = False

    def __init__(self, fix_id, group, bit, nevery, edim, nbin, nswap=1):
        super().__init__(fix_id, group, bit)
        self.nevery = self.global_freq = nevery
        self.edim, self.nbin, self.nswap = edim, nbin, nswap
        self.e_exchange = 0.0

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        if len(args) < 3:
            raise MdgpuError(ILLEGAL)
        nevery = parse.integer(args[0])
        if nevery <= 0:
            raise MdgpuError(ILLEGAL)
        if args[1] not in DIMS:
            raise MdgpuError(ILLEGAL)
        nbin = parse.integer(args[2])
        if nbin % 2 or nbin <= 2:
            raise MdgpuError(ILLEGAL)
        nswap, k = 1, 3
        while k < len(args):
            if args[k] != "swap" or k + 2 > len(args):
                raise MdgpuError(ILLEGAL)
            nswap = parse.integer(args[k + 1])
            if nswap <= 0:
                raise MdgpuError("Fix thermal/conductivity swap value must be positive")
            k += 2
        return cls(fix_id, group, bit, nevery, DIMS[args[1]], nbin, nswap)

    def end_of_step(self, sim):
        st, be = sim.state, sim.backend
        be.sync_to_host(st)
        lo_lo, lo_hi, hi_lo, hi_hi = mp.slab_bounds(st.box, self.edim, self.nbin)
        c = mp.slab_coordinate(st, self.edim)
        member = st.in_group(self.bit)
        m = st.per_atom_mass()
        v = st.v
        ke = 0.5 * m * (v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1] + v[:, 2] * v[:, 2])
        # hottest first in the bottom slab: the smallest -ke (negation is exact)
        hot, _ = mp.ranked(-ke, member & (c >= lo_lo) & (c < lo_hi), self.nswap)
        cold, _ = mp.ranked(ke, member & (c >= hi_lo) & (c < hi_hi), self.nswap)
        eswap = 0.0
        for i, j in zip(hot, cold):  # pairs while both lists last (LAMMPS's BIG slots skip)
            vj, mj = v[j].copy(), m[j]
            vi, mi = v[i].copy(), m[i]
            vcm = (mj * vj + mi * vi) / (mj + mi)
            v[j] = 2.0 * vcm - vj
            eswap += mj * (vcm[0] * (vcm[0] - vj[0]) + vcm[1] * (vcm[1] - vj[1]) + vcm[2] * (vcm[2] - vj[2]))
            v[i] = 2.0 * vcm - vi
            eswap -= mi * (vcm[0] * (vcm[0] - vi[0]) + vcm[1] * (vcm[1] - vi[1]) + vcm[2] * (vcm[2] - vi[2]))
        self.e_exchange += sim.units.mvv2e * eswap
        if len(hot) and len(cold):
            be.sync_from_host(st)

    def compute_scalar(self, sim=None):
        return self.e_exchange
