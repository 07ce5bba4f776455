"""``fix ID GROUP recenter X Y Z [shift GROUP2] [units box|lattice|fraction]``: at the start of
every step (initial_integrate, in fix order, as LAMMPS) translate the atoms of GROUP2
(default the fix group) so that the fix group's centre of mass (unwrapped) is at (X, Y, Z).
NULL leaves a component alone; INIT is the centre of mass when the run is set up. Units:
lattice spacings (default), distance, or fractions of the box.

The centre of mass and the shift stay on the backend (group sums, :func:`recenter_shift`)."""
from __future__ import annotations

import numpy as np

from .. import parse
from ..backends.base import Values
from ..errors import MdgpuError
from ..styles import fix_style
from .base import Fix

MASS, MX, TARGET, FLAGS, INITF, SHIFT = 0, 1, 4, 7, 10, 13
SIZE = 16
USAGE = "fix ID GROUP recenter x y z [shift group] [units box|lattice|fraction]"


def recenter_shift(s, init, unused):
    """SHIFT = target - xcm on flagged components; with init = 1 the INIT components take the
    current centre of mass as their target (LAMMPS's FixRecenter::init)."""
    m = s[MASS]
    for d in range(3):
        xcm = s[MX + d] / m if m > 0.0 else 0.0
        if init > 0.5 and s[INITF + d] != 0.0:
            s[TARGET + d] = xcm
        s[SHIFT + d] = s[TARGET + d] - xcm if s[FLAGS + d] != 0.0 else 0.0


@fix_style("recenter")
class FixRecenter(Fix):
    conserves_energy = False
    programs = (recenter_shift,)

    def __init__(self, fix_id, group, bit, target, shift_group=None, scale="lattice"):
        super().__init__(fix_id, group, bit)
        self.target, self.shift_group, self.scale = list(target), shift_group, scale
        self.shift_bit = bit
        self.sc = Values(np.zeros(SIZE))

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        parse.check_args(args, 3, USAGE)
        target = [w if w in ("NULL", "INIT") else parse.finite(w, f"recenter {a}") for a, w in zip("xyz", args[:3])]
        kw = parse.keywords(args[3:], {"shift": 1, "units": 1}, USAGE)
        scale = kw["units"][0] if "units" in kw else "lattice"
        if scale not in ("box", "lattice", "fraction"):
            raise MdgpuError(f"expected box, lattice or fraction for units (usage: {USAGE})")
        return cls(fix_id, group, bit, target, kw["shift"][0] if "shift" in kw else None, scale)

    def at_definition(self, sim, spacing):
        if self.shift_group is not None:
            if not sim.groups.exists(self.shift_group):
                raise MdgpuError("Could not find fix recenter group ID")
            self.shift_bit = sim.groups.bit(self.shift_group)
        self.spacing = spacing

    def _targets(self, sim):
        box = sim.state.box
        out = np.zeros(3)
        for d, t in enumerate(self.target):
            if isinstance(t, str):
                continue
            if self.scale == "fraction":
                out[d] = box.lo[d] + t * (box.hi[d] - box.lo[d])
            elif self.scale == "lattice":
                out[d] = t * float(self.spacing[d])
            else:
                out[d] = t
        return out

    def setup(self, sim):
        s = np.zeros(SIZE)
        s[TARGET:TARGET + 3] = self._targets(sim)
        s[FLAGS:FLAGS + 3] = [t != "NULL" for t in self.target]
        s[INITF:INITF + 3] = [t == "INIT" for t in self.target]
        be, st = sim.backend, sim.state
        self.sc = be.scalars(s)
        be.group_reduce(st, self.bit, "mass", self.sc, MASS)
        be.group_reduce(st, self.bit, "mx", self.sc, MX)
        be.scalar_program(recenter_shift, self.sc, 1.0)

    def initial_integrate(self, sim):
        be, st = sim.backend, sim.state
        be.group_reduce(st, self.bit, "mx", self.sc, MX)
        be.scalar_program(recenter_shift, self.sc, 0.0)
        be.group_translate(st, self.shift_bit, self.sc, SHIFT)
