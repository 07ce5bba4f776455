"""``fix ID GROUP wall/reflect face arg ... [units lattice|box]``: flat walls that reflect
atoms after the first half of the integration (post_integrate, as LAMMPS): an atom of the
group past a wall is mirrored back across it and that velocity component flips.

face: xlo xhi ylo yhi zlo zhi; arg: EDGE (the box face when the fix is defined) or a
coordinate, in lattice spacings by default (``units lattice``) or distance (``units box``).
Walls act in turn, in the order given. Only in non-periodic dimensions (so no z walls in 2-D).
"""
from __future__ import annotations

from .. import parse
from ..errors import MdgpuError, NotSupportedError
from ..styles import fix_style
from ._wall_faces import FACES, new_face, wall_coords
from .base import Fix

USAGE = "fix ID GROUP wall/reflect face EDGE|coord ... [units lattice|box]"


@fix_style("wall/reflect")
class FixWallReflect(Fix):

    def __init__(self, fix_id, group, bit, walls, lattice_units=True):
        """walls: [(face index 0-5, coordinate or None for EDGE)]."""
        super().__init__(fix_id, group, bit)
        self.walls, self.lattice_units = list(walls), lattice_units
        self.coords = None  # distance units, set by at_definition

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        walls, lattice_units = [], True
        k = 0
        while k < len(args):
            word = args[k]
            if word in FACES:
                if k + 2 > len(args):
                    raise MdgpuError(f"missing value for wall {word} (usage: {USAGE})")
                face = new_face(word, walls, "fix wall/reflect")
                arg = args[k + 1]
                if arg.startswith("v_"):
                    raise NotSupportedError(f"fix wall/reflect with a variable wall ({arg}) is not supported by mdgpu")
                walls.append((face, None if arg == "EDGE" else parse.finite(arg, f"wall {word} coordinate")))
            elif word == "units":
                if k + 2 > len(args) or args[k + 1] not in ("lattice", "box"):
                    raise MdgpuError(f"expected lattice or box for units (usage: {USAGE})")
                lattice_units = args[k + 1] == "lattice"
            else:
                raise MdgpuError(f"unknown keyword {word} (usage: {USAGE})")
            k += 2
        if not walls:
            raise MdgpuError(f"fix wall/reflect needs at least one wall (usage: {USAGE})")
        return cls(fix_id, group, bit, walls, lattice_units)

    def at_definition(self, sim, spacing):
        """LAMMPS's checks and scaling when the fix is defined: EDGE is the box face now,
        constant walls are scaled by the lattice spacing (``units lattice``)."""
        box = sim.state.box
        for face, _ in self.walls:
            dim = face // 2
            # (in 2-D z is periodic, so this also refuses z walls there, as LAMMPS)
            if box.periodic[dim]:
                raise MdgpuError(f"Cannot use fix wall/reflect in periodic dimension {'xyz'[dim]}")
        self.coords = wall_coords(box, self.walls, spacing, self.lattice_units)

    def setup(self, sim):
        if sim.state.box.triclinic:
            raise NotSupportedError("fix wall/reflect in a triclinic box is not supported by mdgpu")

    def post_integrate(self, sim):
        for (face, _), coord in zip(self.walls, self.coords):
            dim, hi = divmod(face, 2)
            sim.backend.group_reflect(sim.state, self.bit, dim, hi, coord)
