"""``fix ID GROUP setforce fx fy fz``: after the pair forces (post_force, and at set-up, as
LAMMPS), set each non-NULL force component of the group's atoms to the given value (force
units). f_ID[1..3] is the group's total force before it was set (LAMMPS's global vector, extensive),
reduced on the backend at each force evaluation and read back only when printed."""
from __future__ import annotations

import numpy as np

from ..styles import fix_style
from ._nullable_force import NullableForceFix



@fix_style("setforce")
class FixSetForce(NullableForceFix):
    def setup(self, sim):
        self.sc = sim.backend.scalars(np.zeros(3))
        self.post_force(sim)

    def post_force(self, sim):
        if getattr(self, "sc", None) is not None:
            sim.backend.group_reduce(sim.state, self.bit, "f", self.sc, 0)
        for dim, value in enumerate(self.force):
            if value is not None:
                sim.backend.group_set(sim.state, self.bit, "f", dim, value)

    def compute_vector(self, i, sim=None):
        """f_ID[i+1]: component i of the group's force before it was set (force units)."""
        sc = getattr(self, "sc", None)
        return float(sc.values()[i]) if sc is not None else 0.0

    def segment_ops(self, sim):
        """Its compiled path in a cpu run segment (mdgpu/backends/cpu/segments.py). The
        reduction of the force before it was set is left out: f_ID is read only on output
        steps, which are never in a segment, and post_force runs in Python there."""
        return [("post_force", "set_f", self.bit, (dim, float(value)))
                for dim, value in enumerate(self.force) if value is not None]
