"""``compute ID GROUP heat/flux KE_ID PE_ID STRESS_ID``: LAMMPS's heat flux vector for
Green-Kubo thermal conductivity, from three per-atom computes (ke/atom, pe/atom,
stress/atom): J = sum_i e_i v_i - sum_i S_i v_i / nktv2p over the group, e_i = ke_i + pe_i,
S_i the per-atom stress tensor (pressure*volume units); a global vector of 6, (Jx Jy Jz) then
the convective part (sum e_i v_i), energy*velocity units, extensive (divided by the atom
count in thermo with norm yes, as LAMMPS).

Evaluated on the host copy of the state from the per-atom computes' arrays (storage order);
on the steps it is invoked the force evaluation tallies per-atom energy and virial (its
``demand`` is that of the three computes).
"""
from __future__ import annotations

import numpy as np

from ..errors import MdgpuError
from ..styles import compute_style
from .base import NOTHING, Compute


@compute_style("heat/flux")
class ComputeHeatFlux(Compute):
    vector_flag = True
    size_vector = 6
    extvector = True

    def __init__(self, compute_id, group, bit, ids):
        super().__init__(compute_id, group, bit)
        self.ids = ids
        self._parts = None

    @classmethod
    def from_args(cls, compute_id, group, bit, args, sim):
        if len(args) != 3:
            raise MdgpuError("Illegal compute heat/flux command")
        self = cls(compute_id, group, bit, tuple(args))
        self._find(sim)
        return self

    def _find(self, sim):
        computes = getattr(sim, "computes", {})
        parts = []
        for cid, style in zip(self.ids, ("ke/atom", "pe/atom", "stress/atom")):
            comp = computes.get(cid)
            if comp is None:
                raise MdgpuError(f"Could not find compute heat/flux compute ID {cid}")
            ok = comp.style in (style, "centroid/stress/atom") if style == "stress/atom" else comp.style == style
            if not ok:
                raise MdgpuError(f"Compute heat/flux compute ID {cid} does not compute {style}")
            parts.append(comp)
        self._parts = parts
        return parts

    @property
    def demand(self):
        d = NOTHING
        for comp in self._parts or ():
            d = d | comp.demand
        return d

    def init(self, sim):
        self._find(sim)

    def compute_vector(self, sim):
        ke_c, pe_c, st_c = self._find(sim)
        ke, pe, s = ke_c.peratom(sim), pe_c.peratom(sim), st_c.peratom(sim)
        st = sim.state
        sim.backend.sync_to_host(st)
        sel = st.in_group(self.bit)
        v = st.v[sel]
        e = (np.asarray(pe)[sel] + np.asarray(ke)[sel])[:, None]
        s = np.asarray(s)[sel]
        jc = (e * v).sum(axis=0)
        jv = np.stack([s[:, 0] * v[:, 0] + s[:, 3] * v[:, 1] + s[:, 4] * v[:, 2],
                       s[:, 3] * v[:, 0] + s[:, 1] * v[:, 1] + s[:, 5] * v[:, 2],
                       s[:, 4] * v[:, 0] + s[:, 5] * v[:, 1] + s[:, 2] * v[:, 2]], axis=1).sum(axis=0)
        jv = -jv / sim.units.nktv2p
        return np.concatenate([jc + jv, jc])
