"""``compute ID GROUP ke``: translational kinetic energy 0.5 mvv2e sum m v^2 of the group
(energy units, extensive), as LAMMPS's compute ke; reduced on the backend."""
from __future__ import annotations

from ..errors import MdgpuError
from ..styles import compute_style
from .base import Compute
from .temp import SCRATCH, live_ops


@compute_style("ke")
class ComputeKE(Compute):
    scalar_flag = True
    extscalar = True
    # reduced on the backend (or copies what it needs itself): fix ave/* need not sync for it
    reads_host_state = False

    @classmethod
    def from_args(cls, compute_id, group, bit, args, sim):
        if args:
            raise MdgpuError("Illegal compute ke command")
        return cls(compute_id, group, bit)

    def init(self, sim):
        self.sc = sim.backend.scalars([0.0] * SCRATCH)

    def compute_scalar(self, sim):
        be, sc = live_ops(self, sim)
        be.group_reduce(sim.state, self.bit, "mvv", sc, 0)
        return float(sc.values()[0]) * (0.5 * sim.units.mvv2e)
