"""``fix ID GROUP vector N values...``: LAMMPS's fix vector. Every N steps the values
(``c_ID``, ``c_ID[i]``, ``f_ID``, ``f_ID[i]``, ``v_name``, ``v_name[i]``) are appended to a
global vector (one value) or array (one column per value) that grows over the run, readable
as f_ID[i] / f_ID[i][j] and by variables' special functions (``slope(f_ID)``).
"""
from __future__ import annotations

import numpy as np

from ..compute.base import NOTHING
from ..errors import MdgpuError
from ..styles import fix_style
from ._sampling import lammps_int, values_demand
from ._values import parse_values, sync_for
from .base import Fix


@fix_style("vector")
class FixVector(Fix):
    style = "vector"

    def __init__(self, fix_id, group, bit, nevery, values):
        super().__init__(fix_id, group, bit)
        self.nevery, self.values = nevery, values
        self.global_freq = nevery
        self.rows: list = []
        self.nextstep = None
        self.scalar_flag = False
        self.vector_flag = len(values) == 1
        self.array_flag = len(values) > 1
        self.size_array_cols = len(values) if self.array_flag else 0
        self.extvector = self.extarray = False

    @property
    def size_vector(self):
        return len(self.rows) if self.vector_flag else 0

    @property
    def size_array_rows(self):
        return len(self.rows) if self.array_flag else 0

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        if len(args) < 2:
            raise MdgpuError("Illegal fix vector command: missing argument(s)")
        nevery = lammps_int(args[0])
        if nevery <= 0:
            raise MdgpuError(f"Invalid fix vector every argument: {nevery}")
        values, k = parse_values(args, 1, "vector")
        if k < len(args):
            raise MdgpuError(f"Unknown fix vector keyword: {args[k]}")
        return cls(fix_id, group, bit, nevery, values)

    def at_definition(self, sim, lattice_scale=None):
        for v in self.values:
            v.check(sim, "vector", self.nevery)
        ext = [v.extensive(sim) for v in self.values]
        if any(e != ext[0] for e in ext):
            raise MdgpuError("Fix vector cannot set output array intensive/extensive from these inputs")
        self.extvector = self.extarray = ext[0]
        self.nextstep = -(-sim.step // self.nevery) * self.nevery  # next multiple of N

    def setup(self, sim):
        for v in self.values:
            v._source(sim, "vector")
        self.end_of_step(sim)

    def demand_at(self, sim, step):
        return values_demand(sim, self.values) if step == self.nextstep else NOTHING

    def end_of_step(self, sim):
        if sim.step != self.nextstep:
            return
        sync_for(sim, self.values)
        self.rows.append([v.scalar(sim, "vector") for v in self.values])
        self.nextstep += self.nevery

    def compute_vector(self, i=None, sim=None):
        """Entry i (0-based, LAMMPS's); called with the simulation instead, the whole vector."""
        if not isinstance(i, (int, np.integer)):
            return [float(r[0]) for r in self.rows]
        return float(self.rows[i][0])

    def compute_array(self, i, j, sim=None):
        return float(self.rows[i][j])

    @property
    def data(self) -> np.ndarray:
        """The stored values (rows x values)."""
        return np.array(self.rows, dtype=float).reshape(len(self.rows), len(self.values))
