"""compute vacf: velocity auto-correlation of the group's atoms with their velocities at
definition (vector of 4: <vx(0) vx> <vy(0) vy> <vz(0) vz> <v(0).v>, velocity^2)."""
from __future__ import annotations

import numpy as np

from ..errors import MdgpuError
from ..styles import compute_style
from ._peratom import by_id, lookup_by_id
from .base import Compute


@compute_style("vacf")
class ComputeVACF(Compute):
    vector_flag = True
    size_vector = 4

    @classmethod
    def from_args(cls, compute_id, group, bit, args, sim):
        if args:
            raise MdgpuError("Illegal compute vacf command")
        comp = cls(compute_id, group, bit)
        st = sim.state
        sim.backend.sync_to_host(st)
        comp.voriginal = by_id(st, st.v, st.in_group(bit))
        return comp

    def init(self, sim):
        self.count = int(sim.state.in_group(self.bit).sum())

    def compute_vector(self, sim):
        st = sim.state
        sel = st.in_group(self.bit)
        p = lookup_by_id(st, self.voriginal)[sel] * st.v[sel]
        out = np.array([p[:, 0].sum(), p[:, 1].sum(), p[:, 2].sum(), p.sum(axis=1).sum()])
        n = getattr(self, "count", int(sel.sum()))
        return out / n if n else out
