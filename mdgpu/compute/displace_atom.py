"""compute displace/atom: each atom's displacement (dx, dy, dz, |d|; distance units) from its
unwrapped position when the compute was defined; 0 outside the group."""
from __future__ import annotations

import numpy as np

from ..errors import MdgpuError, NotSupportedError
from ..styles import compute_style
from ._peratom import by_id, lookup_by_id
from .base import Compute


@compute_style("displace/atom")
class ComputeDisplaceAtom(Compute):
    peratom_flag = True
    size_peratom_cols = 4

    @classmethod
    def from_args(cls, compute_id, group, bit, args, sim):
        if args:
            if args[0] == "refresh":
                raise NotSupportedError("compute displace/atom refresh is not supported by mdgpu")
            raise MdgpuError("Illegal compute displace/atom command")
        comp = cls(compute_id, group, bit)
        st = sim.state
        sim.backend.sync_to_host(st)
        # Reference positions by atom id, as LAMMPS's fix STORE carries them with the atoms.
        comp.xoriginal = by_id(st, st.unwrapped(), st.in_group(bit))
        return comp

    def compute_peratom(self, sim):
        st = sim.state
        d = st.unwrapped() - lookup_by_id(st, self.xoriginal)
        out = np.zeros((st.natoms, 4))
        out[:, :3] = d
        out[:, 3] = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2])
        out[~st.in_group(self.bit)] = 0.0
        return out
