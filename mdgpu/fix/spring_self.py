"""``fix ID GROUP spring/self K [xyz|xy|xz|yz|x|y|z]``: tether each atom of the group to its
own position when the fix is defined (unwrapped, as LAMMPS) by f -= K (x - x0) on the chosen
components (default xyz), after the pair forces (post_force, and at set-up). Energy
0.5 K sum |x - x0|^2 is f_ID (compute_scalar); it does not enter pe (fix_modify energy is
not modelled).

The original positions are a per-atom-id table on the backend (ids travel with atoms when the
device reorders storage), so a step uploads nothing."""
from __future__ import annotations

import numpy as np

from .. import parse
from ..backends.base import Values
from ..errors import MdgpuError, NotSupportedError
from ..styles import fix_style
from .base import Fix

USAGE = "fix ID GROUP spring/self K [xyz|xy|xz|yz|x|y|z]"
CHOICES = ("xyz", "xy", "xz", "yz", "x", "y", "z")


@fix_style("spring/self")
class FixSpringSelf(Fix):
    # fix_modify energy yes puts compute_scalar into pe (off by default, as LAMMPS)
    energy_global_flag = True
    thermo_energy = False
    extscalar = True

    def __init__(self, fix_id, group, bit, k, flags=(1, 1, 1)):
        super().__init__(fix_id, group, bit)
        if k <= 0.0:
            raise MdgpuError("Illegal fix spring/self force constant: must be > 0")
        self.k, self.flags = k, [float(f) for f in flags]
        self.xorig = None
        self.sc = Values(np.zeros(1))

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        parse.check_args(args, 1, USAGE)
        if len(args) > 2:
            raise MdgpuError(f"too many arguments (usage: {USAGE})")
        if args[0].startswith("v_"):
            raise NotSupportedError(f"fix spring/self with a variable force constant ({args[0]}) is not supported by mdgpu")
        k = parse.finite(args[0], "K")
        flags = (1, 1, 1)
        if len(args) == 2:
            if args[1] not in CHOICES:
                raise MdgpuError(f"Illegal fix spring/self dimension {args[1]} (usage: {USAGE})")
            flags = tuple(int(a in args[1]) for a in "xyz")
        return cls(fix_id, group, bit, k, flags)

    def at_definition(self, sim, spacing):
        """LAMMPS stores the unwrapped positions when the fix is defined."""
        st = sim.state
        table = np.zeros(3 * (int(st.ids.max()) + 1 if st.natoms else 1))
        x0 = st.unwrapped()
        for d in range(3):
            table[3 * st.ids + d] = x0[:, d]
        self.xorig = Values(table)

    def setup(self, sim):
        if self.xorig is None:
            self.at_definition(sim, None)
        be = sim.backend
        self.xorig = be.scalars(self.xorig.values())
        self.sc = be.scalars(np.zeros(1))
        self.post_force(sim)

    def post_force(self, sim):
        sim.backend.group_spring_self(sim.state, self.bit, self.xorig, self.k, self.flags, self.sc, 0)

    def compute_scalar(self, sim=None):
        """The springs' energy at the last force evaluation (energy units)."""
        return float(self.sc.values()[0])
