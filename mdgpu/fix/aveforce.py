"""``fix ID GROUP aveforce fx fy fz``: after the pair forces (post_force, and at set-up, as
LAMMPS), every atom of the group gets, in each non-NULL component, the group's average force
plus the given value (force units); NULL components are left alone. The group sum and the
average stay on the backend (group_reduce "f", a scalar program), so on cuda nothing is read back.
"""
from __future__ import annotations

import numpy as np

from ..backends.base import Values
from ..styles import fix_style
from ._nullable_force import NullableForceFix

# Scalar layout: force sum, atom count, added value, component flag, resulting force.
FSUM, COUNT, VALUE, FLAG, FAVE = 0, 3, 4, 7, 10
SIZE = 13


def aveforce_program(s, a, b):
    """FAVE = FSUM / COUNT + VALUE on flagged components, 0 elsewhere (added to the untouched
    NULL components, so they keep their force)."""
    n = s[COUNT]
    for d in range(3):
        s[FAVE + d] = s[FSUM + d] / n + s[VALUE + d] if (s[FLAG + d] != 0.0 and n > 0.0) else 0.0


@fix_style("aveforce")
class FixAveForce(NullableForceFix):
    programs = (aveforce_program,)

    def __init__(self, fix_id, group, bit, force):
        super().__init__(fix_id, group, bit, force)
        self.sc = Values(np.zeros(SIZE))

    def setup(self, sim):
        s = np.zeros(SIZE)
        for d, value in enumerate(self.force):
            if value is not None:
                s[VALUE + d], s[FLAG + d] = value, 1.0
        self.sc = sim.backend.scalars(s)
        # Group membership does not change during a run: count once.
        sim.backend.group_reduce(sim.state, self.bit, "count", self.sc, COUNT)
        self.post_force(sim)

    def post_force(self, sim):
        be, st, sc, bit = sim.backend, sim.state, self.sc, self.bit
        be.group_reduce(st, bit, "f", sc, FSUM)
        be.scalar_program(aveforce_program, sc)
        # set = zero, then add the average: 0 + fave is fave exactly, f + 0 is f.
        for dim, value in enumerate(self.force):
            if value is not None:
                be.group_set(st, bit, "f", dim, 0.0)
        be.group_add(st, bit, "f", sc, FAVE)

    def compute_vector(self, i, sim=None):
        """f_ID[i+1]: component i of the group's total force before averaging (force units)."""
        return float(self.sc.values()[FSUM + i])
