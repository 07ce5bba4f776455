"""``fix ID GROUP heat N eflux [region ID]``: every N steps add eflux * N * dt of kinetic energy
(energy/time units; negative removes it) to the group's atoms (those in the region, if given)
by scaling their velocities about the centre-of-mass velocity, so their momentum is kept
(LAMMPS's fix heat, the HEX algorithm): with KE the atoms' kinetic energy and KEcm = M vcm^2/2,
v <- s v - (s - 1) vcm with s^2 = (KE + Q - KEcm) / (KE - KEcm). f_ID: the last s (intensive,
every step); 1 before the first application.

Without a region the step stays on the backend: group sums, a scalar program for s and the
group scale and shift (on cuda: on the device, nothing read back). With a region, membership
is host geometry (mdgpu.lammps regions): the state is synced to the host and back every N
steps on cuda (a copy every step for LAMMPS's examples, which use N = 1). A variable eflux
(v_name) is not modelled.
"""
from __future__ import annotations

import math

import numpy as np

from .. import groupmath, parse
from ..backends.base import Values
from ..errors import MdgpuError, NotSupportedError
from ..styles import fix_style
from .base import Fix

ILLEGAL = "Illegal fix heat command"
MVV, MV, MASS, KEF, FTM, SCALE, VSUB, NEG = 0, 1, 4, 5, 6, 7, 8, 11
NSLOTS = 12
NEGATIVE = "Fix heat kinetic energy went negative"


def heat_scale(s, heat, unused):
    """LAMMPS's FixHeat::end_of_step on scalars: s[SCALE] and s[VSUB:VSUB+3] = -(s - 1) vcm;
    s[NEG] = 1 (and no change) where the kinetic energy would go negative."""
    ke = s[MVV] * s[KEF] * s[FTM]
    m = s[MASS]
    vx, vy, vz = s[MV] / m, s[MV + 1] / m, s[MV + 2] / m
    vcmsq = vx * vx + vy * vy + vz * vz
    escale = (ke + heat - 0.5 * vcmsq * m) / (ke - 0.5 * vcmsq * m)
    if escale < 0.0:
        s[NEG] = 1.0
        s[SCALE] = 1.0
        s[VSUB] = s[VSUB + 1] = s[VSUB + 2] = 0.0
        return
    scale = math.sqrt(escale)
    s[SCALE] = scale
    s[VSUB] = -((scale - 1.0) * vx)
    s[VSUB + 1] = -((scale - 1.0) * vy)
    s[VSUB + 2] = -((scale - 1.0) * vz)


@fix_style("heat")
class FixHeat(Fix):
    scalar_flag = True
    extscalar = False
    global_freq = 1
    programs = (heat_scale,)

    def __init__(self, fix_id, group, bit, nevery, eflux, region_id=None):
        super().__init__(fix_id, group, bit)
        self.nevery, self.eflux, self.region_id = nevery, eflux, region_id
        self.region = None
        s = np.zeros(NSLOTS)
        s[SCALE] = 1.0
        self.sc = Values(s)

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        if len(args) < 2:
            raise MdgpuError(ILLEGAL)
        nevery = parse.integer(args[0])
        if nevery <= 0:
            raise MdgpuError(ILLEGAL)
        if args[1].startswith("v_"):
            raise NotSupportedError(f"fix heat with a variable eflux ({args[1]}) is not supported by mdgpu")
        eflux = parse.number(args[1])
        region_id, k = None, 2
        while k < len(args):
            if args[k] != "region" or k + 2 > len(args):
                raise MdgpuError(ILLEGAL)
            region_id = args[k + 1]
            k += 2
        return cls(fix_id, group, bit, nevery, eflux, region_id)

    def at_definition(self, sim, spacing=None):
        self._find_region(sim)

    def _find_region(self, sim):
        if self.region_id is not None:
            self.region = getattr(sim, "regions", {}).get(self.region_id)
            if self.region is None:
                raise MdgpuError(f"Region {self.region_id} for fix heat does not exist")

    def setup(self, sim):
        self._find_region(sim)
        st = sim.state
        sel = st.in_group(self.bit)
        if not sel.any():
            raise MdgpuError("Fix heat group has no atoms")
        s = np.array(self.sc.values(), dtype=np.float64)
        s[MASS] = groupmath.group_sums(st, sel, "mass")[0]
        if s[MASS] <= 0.0:
            raise MdgpuError("Fix heat group has invalid mass")
        s[KEF], s[FTM], s[NEG] = 0.5 * sim.units.mvv2e, sim.units.ftm2v, 0.0
        self.sc = sim.backend.scalars(s)

    def end_of_step(self, sim):
        heat = self.eflux * self.nevery * sim.dt * sim.units.ftm2v
        if self.region is None:
            be, st = sim.backend, sim.state
            be.group_reduce(st, self.bit, "mvv", self.sc, MVV)
            be.group_reduce(st, self.bit, "mv", self.sc, MV)
            be.scalar_program(heat_scale, self.sc, heat)
            if self.sc.on_host:  # on a device: reported when the scalars are next read
                self._check(self.sc.data)
            be.group_scale_v(st, self.bit, self.sc, SCALE)
            be.group_add(st, self.bit, "v", self.sc, VSUB)
            return
        self._region_step(sim, heat)

    def _region_step(self, sim, heat):
        """The step with a region, on host arrays (the same sums and program as the group path)."""
        st, be = sim.state, sim.backend
        be.sync_to_host(st)
        sel = st.in_group(self.bit) & self.region.contains(st.x)
        s = self.sc.values() if self.sc.on_host else np.array(self.sc.values(), dtype=np.float64)
        s[MASS] = groupmath.group_sums(st, sel, "mass")[0]
        if s[MASS] == 0.0:
            raise MdgpuError("Fix heat group has no atoms")
        s[MVV] = groupmath.group_sums(st, sel, "mvv")[0]
        s[MV:MV + 3] = groupmath.group_sums(st, sel, "mv")
        heat_scale(s, heat, 0.0)
        self._check(s)
        st.v[sel] = s[SCALE] * st.v[sel] + s[VSUB:VSUB + 3]
        if not self.sc.on_host:
            self.sc = be.scalars(s)
        be.sync_from_host(st)

    def _check(self, s):
        if s[NEG] != 0.0:
            raise MdgpuError(NEGATIVE)

    def compute_scalar(self, sim=None):
        s = self.sc.values()
        self._check(s)
        return float(s[SCALE])
