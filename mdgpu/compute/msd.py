"""compute msd: mean-squared displacement of the group's atoms from their unwrapped positions
at definition (vector of 4: <dx^2> <dy^2> <dz^2> <d^2>, distance^2), LAMMPS's ``com yes``
(both positions relative to the group's centre of mass) and ``average yes`` (the reference
is the running average of the positions at the invocations, this one included).

Without ``average`` the sums are reduced on the backend (group_reduce for the centre of mass,
group_msd against a per-id table of the reference positions kept there): on cuda an evaluation
reads back four numbers. ``average yes`` updates the reference on the host copy of the state."""
from __future__ import annotations

import numpy as np

from ..errors import MdgpuError
from ..parse import yesno
from ..styles import compute_style
from ._peratom import by_id, lookup_by_id
from .vacf import _ops, _padded
from .base import Compute


def group_xcm(state, sel):
    m = state.per_atom_mass()[sel]
    total = m.sum()
    if total <= 0:
        return np.zeros(3)
    return (m[:, None] * state.unwrapped()[sel]).sum(axis=0) / total


# scalar slots: 0..3 the sums, 4 group mass, 5..7 sum m x_unwrapped then the centre of mass
MASS, XCM = 4, 5


def xcm_program(s, unused_a, unused_b):
    """s[XCM:XCM+3] = (sum m x) / M, zeros when M <= 0 (as group_xcm)."""
    m = s[MASS]
    for d in range(3):
        s[XCM + d] = s[XCM + d] / m if m > 0.0 else 0.0


@compute_style("msd")
class ComputeMSD(Compute):
    vector_flag = True
    size_vector = 4
    programs = (xcm_program,)
    # reduced on the backend (or copies what it needs itself): fix ave/* need not sync for it
    reads_host_state = False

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
        st = sim.state
        self.count = int(st.in_group(self.bit).sum())
        if not self.average:
            be = sim.backend
            self._dev = (be, be.scalars(_padded(self.xoriginal, st).ravel()), be.scalars(np.zeros(8)))

    def compute_vector(self, sim):
        if self.average:
            return self._averaged(sim)
        be, table, sc = _ops(self, sim, self.xoriginal)
        st = sim.state
        if self.com:
            be.group_reduce(st, self.bit, "mass", sc, MASS)
            be.group_reduce(st, self.bit, "mx", sc, XCM)
            be.scalar_program(xcm_program, sc)
        be.group_msd(st, self.bit, table, sc, XCM, 0)  # XCM stays 0 without com
        msd = np.asarray(sc.values()[:4], dtype=np.float64)
        n = getattr(self, "count", None)
        if n is None:
            n = int(st.in_group(self.bit).sum())
        return msd / n if n else msd

    def _averaged(self, sim):
        st = sim.state
        sim.backend.sync_to_host(st)
        sel = st.in_group(self.bit)
        x = st.unwrapped()[sel]
        if self.com:
            x = x - group_xcm(st, sel)
        ref = lookup_by_id(st, self.xoriginal)[sel]
        self.naverage += 1
        ref = (ref * self.naverage + x) * (1.0 / (self.naverage + 1))
        self.xoriginal[st.ids[sel]] = ref
        d = x - ref
        d2 = d * d
        msd = np.array([d2[:, 0].sum(), d2[:, 1].sum(), d2[:, 2].sum(), d2.sum(axis=1).sum()])
        n = getattr(self, "count", int(sel.sum()))
        return msd / n if n else msd
