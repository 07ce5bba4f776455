"""compute pe/atom: each atom's potential energy (energy units), LAMMPS's eatom: half of
each pair's energy to each atom, no tail correction; 0 outside the group."""
from __future__ import annotations

import numpy as np

from ..errors import MdgpuError
from ..styles import compute_style
from ._peratom import step_tallies
from .base import NOTHING, Compute, Demand

# Energy terms LAMMPS can tally per atom; an atomic LJ run has only the pair one.
TERMS = ("pair", "bond", "angle", "dihedral", "improper", "kspace", "fix")


@compute_style("pe/atom")
class ComputePEAtom(Compute):
    peratom_flag = True
    peflag = True

    def __init__(self, compute_id, group="all", bit=1, terms=TERMS):
        super().__init__(compute_id, group, bit)
        self.pair = "pair" in terms
        self.demand = Demand(peratom=True) if self.pair else NOTHING

    @classmethod
    def from_args(cls, compute_id, group, bit, args, sim):
        for w in args:
            if w not in TERMS:
                raise MdgpuError("Illegal compute pe/atom command")
        return cls(compute_id, group, bit, tuple(args) or TERMS)

    def compute_peratom(self, sim):
        st = sim.state
        out = np.zeros(st.natoms)
        if self.pair:
            eatom, _ = step_tallies(sim, "energy")
            sel = st.in_group(self.bit)
            out[sel] = eatom[sel]
        return out
