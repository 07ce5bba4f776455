"""compute stress/atom: each atom's stress tensor times its volume, LAMMPS's sign and units
(pressure*volume: -(m v_a v_b + W_ab) nktv2p, W the per-atom virial: half of r_ij f_ij of
each pair). N x 6 columns xx yy zz xy xz yz; 0 outside the group. The kinetic part uses each
atom's velocity, less the bias of the temperature compute named (temp-ID, or NULL)."""
from __future__ import annotations

import numpy as np

from ..errors import MdgpuError, NotSupportedError
from ..styles import compute_style
from ._peratom import step_tallies
from .base import NOTHING, Compute, Demand, find

VIRIAL = ("pair", "bond", "angle", "dihedral", "improper", "kspace", "fix")
TERMS = ("ke",) + VIRIAL + ("virial",)


@compute_style("stress/atom")
class ComputeStressAtom(Compute):
    peratom_flag = True
    size_peratom_cols = 6
    pressatomflag = True

    def __init__(self, compute_id, group="all", bit=1, temp_id=None, terms=TERMS):
        super().__init__(compute_id, group, bit)
        self.temp_id = temp_id
        self.ke = "ke" in terms
        self.pair = "pair" in terms or "virial" in terms
        self.fixterm = "fix" in terms or "virial" in terms
        self.demand = Demand(peratom=True) if self.pair else NOTHING

    @classmethod
    def from_args(cls, compute_id, group, bit, args, sim):
        if not args:
            raise MdgpuError("Illegal compute stress/atom command")
        temp_id = None if args[0] == "NULL" else args[0]
        for w in args[1:]:
            if w not in TERMS:
                raise MdgpuError("Illegal compute stress/atom command")
        comp = cls(compute_id, group, bit, temp_id, tuple(args[1:]) or TERMS)
        comp._temperature(sim)
        return comp

    def _temperature(self, sim):
        if self.temp_id is None:
            return None
        comp = getattr(sim, "computes", {}).get(self.temp_id)
        if comp is None:
            raise MdgpuError("Could not find compute stress/atom temperature ID")
        if not comp.tempflag:
            raise MdgpuError("Compute stress/atom temperature ID does not compute temperature")
        return comp

    def init(self, sim):
        self._temperature(sim)

    def _velocities(self, sim):
        temp = self._temperature(sim)
        v = sim.state.v
        if temp is None or not temp.tempbias:
            return v
        without = getattr(temp, "velocity_without_bias", None)
        if without is None:
            raise NotSupportedError(f"compute stress/atom with the bias of compute {temp.style} "
                                    "is not supported by mdgpu")
        return without(sim)

    def compute_peratom(self, sim):
        st = sim.state
        s = np.zeros((st.natoms, 6))
        sel = st.in_group(self.bit)
        if self.pair:
            _, vatom = step_tallies(sim, "virial")
            s += vatom
        if getattr(self, "fixterm", True):
            # fixes given fix_modify virial yes (LAMMPS's virial_peratom_flag && thermo_virial)
            for fix in sim.fixes:
                if getattr(fix, "thermo_virial", False):
                    s += fix.virial_peratom(sim)
        if self.ke:
            v = self._velocities(sim)
            mv = (sim.units.mvv2e * st.per_atom_mass())[:, None] * v
            s[:, 0] += mv[:, 0] * v[:, 0]
            s[:, 1] += mv[:, 1] * v[:, 1]
            s[:, 2] += mv[:, 2] * v[:, 2]
            s[:, 3] += mv[:, 0] * v[:, 1]
            s[:, 4] += mv[:, 0] * v[:, 2]
            s[:, 5] += mv[:, 1] * v[:, 2]
        s *= -sim.units.nktv2p
        s[~sel] = 0.0
        return s
