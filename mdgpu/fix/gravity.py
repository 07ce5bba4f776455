"""``fix ID GROUP gravity MAGNITUDE chute ANGLE | spherical PHI THETA | vector X Y Z``: a
constant acceleration (force/mass units, as LAMMPS: no unit conversion) on the group, added
after the pair forces as f += m g (post_force, and at set-up). chute: at ANGLE degrees from
-z towards +x; spherical: polar angles (2-D: THETA in the xy plane); vector: along (X, Y, Z)
(z ignored in 2-D). The field energy (LAMMPS's f_ID, -sum m g.x) is not computed."""
from __future__ import annotations

import math

import numpy as np

from .. import parse
from ..backends.base import Values
from ..errors import MdgpuError, NotSupportedError
from ..styles import fix_style
from .base import Fix

USAGE = "fix ID GROUP gravity magnitude chute|spherical|vector args"
NARGS = {"chute": 1, "spherical": 2, "vector": 3}


@fix_style("gravity")
class FixGravity(Fix):
    conserves_energy = False  # the field's potential energy is not part of pe

    def __init__(self, fix_id, group, bit, magnitude, style, values):
        super().__init__(fix_id, group, bit)
        self.magnitude, self.gstyle, self.values = magnitude, style, list(values)
        self.sc = Values(np.zeros(3))

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        parse.check_args(args, 2, USAGE)
        for word in args:
            if word.startswith("v_"):
                raise NotSupportedError(f"fix gravity with a variable ({word}) is not supported by mdgpu")
        magnitude = parse.finite(args[0], "magnitude")
        style = args[1]
        if style not in NARGS:
            raise MdgpuError(f"unknown gravity style {style} (usage: {USAGE})")
        if len(args) != 2 + NARGS[style]:
            raise MdgpuError(f"fix gravity {style} takes {NARGS[style]} value(s) (usage: {USAGE})")
        values = [parse.finite(a, f"gravity {style} value") for a in args[2:]]
        return cls(fix_id, group, bit, magnitude, style, values)

    def acceleration(self, dimension):
        """(xacc, yacc, zacc): LAMMPS's FixGravity::set_acceleration."""
        deg = math.pi / 180.0
        if self.gstyle in ("chute", "spherical"):
            phi, theta = (0.0, 180.0 - self.values[0]) if self.gstyle == "chute" else self.values
            if dimension == 3:
                g = (math.sin(deg * theta) * math.cos(deg * phi), math.sin(deg * theta) * math.sin(deg * phi),
                     math.cos(deg * theta))
            else:
                g = (math.sin(deg * theta), math.cos(deg * theta), 0.0)
        else:
            x, y, z = self.values
            if dimension == 2:
                z = 0.0
            length = math.sqrt(x * x + y * y + z * z) if dimension == 3 else math.sqrt(x * x + y * y)
            if length == 0.0:
                raise MdgpuError("Gravity direction vector = 0")
            g = (x / length, y / length, z / length)
        return [self.magnitude * c for c in g]

    def setup(self, sim):
        self.sc = sim.backend.scalars(np.array(self.acceleration(sim.state.box.dimension)))
        self.post_force(sim)

    def post_force(self, sim):
        sim.backend.group_add_mass(sim.state, self.bit, "f", self.sc, 0)
