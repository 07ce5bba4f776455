"""``fix ID GROUP ehex N F [region ID] [constrain] [com] [hex]``: LAMMPS's fix ehex, the
enhanced heat exchange (eHEX/a) algorithm. Every N steps the atoms of the group (inside the
region, tested on positions mapped into the periodic box) get F * N * dt of kinetic energy
(F: energy/time, negative removes it) by scaling their velocities about their centre-of-mass
velocity, v <- s v - (s - 1) vcm with s^2 = 1 + F N dt / K_r (K_r: their kinetic energy less
the centre-of-mass part), and, unless ``hex`` is given, their positions get eHEX's third-order
correction x -= dt^3 eps (Wirnsberger et al., eq. 20: from v - vcm, f/m - F_r/M and
sum f.(v - vcm)), which removes the energy drift of plain HEX. f_ID: the last s (intensive).

``constrain`` (and ``com``, which needs it) applies fix shake/rattle's corrections, which
mdgpu does not model, so a run refuses it as LAMMPS refuses it without fix shake/rattle.

Host fix: it needs forces, velocities and positions per atom, so on cuda the state is synced
to the host and back every N steps (every step in LAMMPS's examples, N = 1).
"""
from __future__ import annotations

import math

import numpy as np

from .. import parse
from ..errors import MdgpuError
from ..styles import fix_style
from .base import Fix

WRONG = "Illegal fix ehex command: wrong number of parameters "


def remapped(state):
    """Positions mapped into the periodic box (LAMMPS's Domain::remap, orthogonal box)."""
    box = state.box
    x = state.x.copy()
    for d in range(3):
        if box.periodic[d]:
            lo, hi = float(box.lo[d]), float(box.hi[d])
            prd = hi - lo
            c = x[:, d]
            below = c < lo
            c[below] += prd * np.ceil((lo - c[below]) / prd)
            above = c >= hi
            c[above] -= prd * np.floor((c[above] - hi) / prd + 1.0)
            c[c < lo] = lo
    return x


@fix_style("ehex")
class FixEHEX(Fix):
    scalar_flag = True
    extscalar = False
    global_freq = 1

    def __init__(self, fix_id, group, bit, nevery, heat, region_id=None, constrain=False, hex_mode=False):
        super().__init__(fix_id, group, bit)
        self.nevery, self.heat_input, self.region_id = nevery, heat, region_id
        self.constrain, self.hex = constrain, hex_mode
        self.region = None
        self.scale = 1.0

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        if len(args) < 1:
            raise MdgpuError(WRONG)
        nevery = parse.integer(args[0])
        if nevery <= 0:
            raise MdgpuError("Illegal fix ehex command")
        heat = parse.number(args[1] if len(args) > 1 else None)
        region_id, constrain, cluster, hex_mode, k = None, False, False, False, 2
        while k < len(args):
            word = args[k]
            if word == "region":
                if k + 2 > len(args):
                    raise MdgpuError(WRONG)
                region_id = args[k + 1]
                k += 2
                continue
            if word == "constrain":
                constrain = True
            elif word == "com":
                cluster = True
            elif word == "hex":
                hex_mode = True
            else:
                raise MdgpuError("Illegal fix ehex keyword ")
            k += 1
        if cluster and not constrain:
            raise MdgpuError("You can only use the keyword 'com' together with the keyword 'constrain' ")
        return cls(fix_id, group, bit, nevery, heat, region_id, constrain, hex_mode)

    def at_definition(self, sim, spacing=None):
        self._find_region(sim)

    def _find_region(self, sim):
        if self.region_id is not None:
            self.region = getattr(sim, "regions", {}).get(self.region_id)
            if self.region is None:
                raise MdgpuError(f"Region {self.region_id} for fix ehex does not exist")

    def setup(self, sim):
        self._find_region(sim)
        if not sim.state.in_group(self.bit).any():
            raise MdgpuError("Fix ehex group has no atoms")
        if self.constrain:  # mdgpu has no fix shake or rattle
            raise MdgpuError("Fix ehex was configured with keyword constrain, but shake/rattle was not defined")

    def end_of_step(self, sim):
        st, be = sim.state, sim.backend
        be.sync_to_host(st)
        sel = st.in_group(self.bit)
        if self.region is not None:
            sel = sel & self.region.contains(remapped(st))
        idx = np.flatnonzero(sel)
        m = st.per_atom_mass()[idx]
        v, f = st.v[idx], st.f[idx]
        # the reservoir's sums in storage order, as LAMMPS accumulates them
        mr = float(np.cumsum(m)[-1]) if len(m) else 0.0
        if mr < 1.0e-14:
            raise MdgpuError("Fix ehex error mass of region is close to zero")
        k_tot = _seq(m / 2.0 * (v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1] + v[:, 2] * v[:, 2]))
        sfv = _seq(f[:, 0] * v[:, 0] + f[:, 1] * v[:, 1] + f[:, 2] * v[:, 2])
        vcm = np.array([_seq(m * v[:, d]) for d in range(3)]) / mr
        sfr = np.array([_seq(f[:, d]) for d in range(3)])
        kr = k_tot - 0.5 * mr * (vcm[0] * vcm[0] + vcm[1] * vcm[1] + vcm[2] * vcm[2])
        sfvr = sfv - (vcm[0] * sfr[0] + vcm[1] * sfr[1] + vcm[2] * sfr[2])
        ftm2v, dt = sim.units.ftm2v, sim.dt
        flux = self.heat_input * ftm2v * self.nevery
        escale = float(1.0 + (flux * dt) / kr)
        if escale < 0.0:
            raise MdgpuError(f"Fix ehex kinetic energy went negative: {escale!r}")
        scale = self.scale = math.sqrt(escale)
        vsub = (scale - 1.0) * vcm
        if not self.hex:
            mi = m[:, None]
            eta = mi * flux / (2.0 * kr) * (v - vcm)
            eps = eta / (mi * kr) * (flux / 48.0 + sfvr / 6.0 * ftm2v) \
                - flux / (12.0 * kr) * (f / mi - sfr / mr) * ftm2v
            st.x[idx] -= dt * dt * dt * eps
        st.v[idx] = scale * v - vsub
        be.sync_from_host(st)

    def compute_scalar(self, sim=None):
        return self.scale


def _seq(values):
    """A sum in storage order (LAMMPS's serial accumulation)."""
    return float(np.cumsum(values)[-1]) if len(values) else 0.0
