"""``compute ID GROUP com/chunk chunkID``: LAMMPS's centre of mass per chunk, a global array of
Nchunk rows (xcm ycm zcm, distance units) from unwrapped positions (x + image L), mass-weighted;
a chunk with no mass gives 0. Evaluated on the host copy of the state (copied from the cuda
backend at the steps a consumer asks for it)."""
from __future__ import annotations

import numpy as np

from ..errors import MdgpuError
from ..styles import compute_style
from .base import Compute
from .chunk_atom import find_chunk


@compute_style("com/chunk")
class ComputeCOMChunk(Compute):
    array_flag = True
    size_array_cols = 3

    def __init__(self, compute_id, group, bit, chunk_id):
        super().__init__(compute_id, group, bit)
        self.chunk_id = chunk_id

    @classmethod
    def from_args(cls, compute_id, group, bit, args, sim):
        if len(args) != 1:
            raise MdgpuError("Illegal compute com/chunk command: takes one argument, the chunk/atom compute ID")
        find_chunk(sim, args[0], "compute com/chunk")
        return cls(compute_id, group, bit, args[0])

    def init(self, sim):
        self.chunk = find_chunk(sim, self.chunk_id, "compute com/chunk")

    @property
    def size_array_rows(self):
        return getattr(getattr(self, "chunk", None), "nchunk", 0)

    def array(self, sim):
        """Nchunk x 3 centres of mass, once per step."""
        return self._cached("array", sim, self.compute_array)

    def compute_array(self, sim):
        if not hasattr(self, "chunk"):
            self.init(sim)
        chunk = self.chunk
        n = chunk.setup_chunks(sim)
        ichunk = chunk.compute_ichunk(sim)
        st = sim.state
        sel = st.in_group(self.bit) & (ichunk > 0)
        idx = ichunk[sel] - 1
        m = st.per_atom_mass()[sel]
        xu = st.unwrapped()[sel]
        mass = np.bincount(idx, weights=m, minlength=n)
        com = np.stack([np.bincount(idx, weights=xu[:, d] * m, minlength=n) for d in range(3)], axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            com = np.where(mass[:, None] > 0.0, com / np.where(mass > 0.0, mass, 1.0)[:, None], 0.0)
        return com
