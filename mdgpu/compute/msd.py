"""compute msd: mean-squared displacement of the group's atoms from their unwrapped positions
at definition (vector of 4: <dx^2> <dy^2> <dz^2> <d^2>, distance^2), LAMMPS's ``com yes``
(both positions relative to the group's centre of mass) and ``average yes`` (the reference
is the running average of the positions at the invocations, this one included)."""
from __future__ import annotations

import numpy as np

from ..errors import MdgpuError
from ..parse import yesno
from ..styles import compute_style
from ._peratom import by_id, lookup_by_id
from .base import Compute


def group_xcm(state, sel):
    m = state.per_atom_mass()[sel]
    total = m.sum()
    if total <= 0:
        return np.zeros(3)
    return (m[:, None] * state.unwrapped()[sel]).sum(axis=0) / total


@compute_style("msd")
class ComputeMSD(Compute):
    vector_flag = True
    size_vector = 4

    @classmethod
    def from_args(cls, compute_id, group, bit, args, sim):
        comp = cls(compute_id, group, bit)
        comp.com = comp.average = False
        k = 0
        while k < len(args):
            if args[k] not in ("com", "average"):
                raise MdgpuError(f"Unknown compute msd keyword: {args[k]}")
            if k + 1 >= len(args):
                raise MdgpuError(f"Illegal compute msd command: missing value for {args[k]}")
            setattr(comp, args[k], yesno(args[k + 1], f"compute msd {args[k]}"))
            k += 2
        st = sim.state
        sim.backend.sync_to_host(st)
        sel = st.in_group(bit)
        x0 = st.unwrapped()
        if comp.com:
            x0 = x0 - group_xcm(st, sel)
        comp.xoriginal = by_id(st, x0, sel)
        comp.naverage = 0
        return comp

    def init(self, sim):
        self.count = int(sim.state.in_group(self.bit).sum())

    def compute_vector(self, sim):
        st = sim.state
        sel = st.in_group(self.bit)
        x = st.unwrapped()[sel]
        if self.com:
            x = x - group_xcm(st, sel)
        ref = lookup_by_id(st, self.xoriginal)[sel]
        if self.average:
            self.naverage += 1
            ref = (ref * self.naverage + x) * (1.0 / (self.naverage + 1))
            self.xoriginal[st.ids[sel]] = ref
        d = x - ref
        d2 = d * d
        msd = np.array([d2[:, 0].sum(), d2[:, 1].sum(), d2[:, 2].sum(), d2.sum(axis=1).sum()])
        n = getattr(self, "count", int(sel.sum()))
        return msd / n if n else msd
