"""compute vacf: velocity auto-correlation of the group's atoms with their velocities at
definition (vector of 4: <vx(0) vx> <vy(0) vy> <vz(0) vz> <v(0).v>, velocity^2).

The sums are reduced on the backend (group_vacf) against a per-id table of v(0) kept there, so
on cuda an evaluation reads back four numbers, not the state."""
from __future__ import annotations

import numpy as np

from ..backends.base import Values
from ..errors import MdgpuError
from ..styles import compute_style
from ._peratom import by_id, lookup_by_id
from .base import Compute


@compute_style("vacf")
class ComputeVACF(Compute):
    vector_flag = True
    size_vector = 4
    # reduced on the backend (or copies what it needs itself): fix ave/* need not sync for it
    reads_host_state = False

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
        st = sim.state
        self.count = int(st.in_group(self.bit).sum())
        table = _padded(self.voriginal, st)
        self._dev = (sim.backend, sim.backend.scalars(table.ravel()), sim.backend.scalars(np.zeros(4)))

    def compute_vector(self, sim):
        be, table, sc = _ops(self, sim, self.voriginal)
        be.group_vacf(sim.state, self.bit, table, sc, 0)
        out = np.asarray(sc.values()[:4], dtype=np.float64)
        n = getattr(self, "count", None)
        if n is None:
            n = int(sim.state.in_group(self.bit).sum())
        return out / n if n else out


def _padded(table, state):
    """The per-id table with rows for every id now present (atoms created later read 0)."""
    need = int(state.ids.max()) + 1 if state.natoms else 1
    if len(table) >= need:
        return table
    out = np.zeros((need,) + table.shape[1:])
    out[:len(table)] = table
    return out


def _ops(comp, sim, table):
    """(primitives, per-id table, scalars): the backend's during a run, the host's between runs
    (the host state is then the current one)."""
    dev = getattr(comp, "_dev", None)
    if dev is not None and dev[0] is sim.backend and getattr(sim, "_computes_live", True):
        return dev
    from .temp import host_ops
    return host_ops(), Values(_padded(table, sim.state).ravel()), Values(np.zeros(8))
