"""``fix ID GROUP viscous GAMMA [scale TYPE RATIO ...]``: a drag force f -= gamma_t v on the
group's atoms after the pair forces (post_force, and at set-up, as LAMMPS); gamma_t = GAMMA
(force/velocity units) times the ratio of type t (default 1). Not a thermostat: the energy
it removes is not tallied (LAMMPS tallies none)."""
from __future__ import annotations

import numpy as np

from .. import parse
from ..errors import MdgpuError
from ..styles import fix_style
from .base import Fix

USAGE = "fix ID GROUP viscous gamma [scale type ratio]"


@fix_style("viscous")
class FixViscous(Fix):
    conserves_energy = False

    def __init__(self, fix_id, group, bit, gamma, scales=()):
        super().__init__(fix_id, group, bit)
        self.gamma, self.scales = gamma, list(scales)

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        parse.check_args(args, 1, USAGE)
        gamma = parse.finite(args[0], "gamma")
        scales, k = [], 1
        while k < len(args):
            if args[k] != "scale":
                raise MdgpuError(f"unknown keyword {args[k]} (usage: {USAGE})")
            if k + 3 > len(args):
                raise MdgpuError(f"missing values for keyword scale (usage: {USAGE})")
            scales.append((parse.integer(args[k + 1], "atom type"), parse.finite(args[k + 2], "scale ratio")))
            k += 3
        return cls(fix_id, group, bit, gamma, scales)

    def setup(self, sim):
        ntypes = sim.state.ntypes
        g = np.full(ntypes + 1, self.gamma)
        for t, ratio in self.scales:
            if not 1 <= t <= ntypes:
                raise MdgpuError(f"Invalid atom type {t} in fix viscous scale: must be 1-{ntypes}")
            g[t] = self.gamma * ratio
        self.gamma_t = sim.backend.scalars(g)
        self.post_force(sim)

    def post_force(self, sim):
        sim.backend.group_drag(sim.state, self.bit, self.gamma_t)
