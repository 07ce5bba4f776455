"""``compute ID GROUP count/type atom``: the number of group atoms of each type (a global
vector of length ntypes; LAMMPS's compute count/type). Atomic systems: the bond, angle,
dihedral and improper modes are not modelled. Counted on the host: types and group
membership only change on the host (create, delete, lost atoms)."""
from __future__ import annotations

import numpy as np

from ..errors import MdgpuError, NotSupportedError
from ..styles import compute_style
from .base import Compute


@compute_style("count/type")
class ComputeCountType(Compute):
    vector_flag = True
    extvector = False
    # reduced on the backend (or copies what it needs itself): fix ave/* need not sync for it
    reads_host_state = False

    @classmethod
    def from_args(cls, compute_id, group, bit, args, sim):
        if len(args) != 1:
            raise MdgpuError("Illegal compute count/type command")
        if args[0] in ("bond", "angle", "dihedral", "improper"):
            raise NotSupportedError(f"compute count/type {args[0]} is not supported by mdgpu (atomic systems)")
        if args[0] != "atom":
            raise MdgpuError(f"Unknown compute count/type keyword {args[0]}")
        comp = cls(compute_id, group, bit)
        comp.size_vector = sim.state.ntypes
        return comp

    def compute_vector(self, sim):
        st = sim.state
        types = st.types[st.in_group(self.bit)]
        return np.bincount(types, minlength=st.ntypes + 1)[1:st.ntypes + 1].astype(np.float64)
