"""``fix ID GROUP wall/reflect/stochastic RSTYLE SEED face args ... [units lattice|box]``:
flat walls that send atoms back with a velocity drawn for a gas-wall model (LAMMPS's
EXTRA-FIX style), after the first half of the integration (post_integrate) as wall/reflect.

RSTYLE and the args after each face's coordinate (EDGE or a number, in lattice spacings by
default): ``diffusive`` T vx vy vz; ``maxwell`` T vx vy vz accom; ``ccl`` T vx vy vz ax ay az
(wall temperature, wall velocity, which must be tangential, accommodation coefficients).
The draws are LAMMPS's RanMars(SEED) stream, taken wall by wall and atom by atom in LAMMPS's
storage order (``sim.stream_order()``), so the same atoms get the same velocities. The draw
is serial and data dependent: on cuda one device thread walks the atoms in stream order
(backends/cuda/stochastic_wall.py), finding them through an atom id -> slot table as fix
langevin does, so a step uploads nothing unless that order changed.
"""
from __future__ import annotations

import numpy as np

from .. import parse
from ..backends.base import Values
from ..errors import MdgpuError
from ..random_mars import RanMars
from ..styles import fix_style
from ..wall_stochastic_math import ERRORS, STATE_SIZE
from ._stream_slots import refresh_slots
from ._wall_faces import FACES, wall_coords
from .wall_reflect import FixWallReflect

STYLES = {"diffusive": 4, "maxwell": 5, "ccl": 7}  # values after the face's coordinate
ILLEGAL = "Illegal fix wall/reflect/stochastic command"


@fix_style("wall/reflect/stochastic")
class FixWallReflectStochastic(FixWallReflect):
    conserves_energy = False

    def __init__(self, fix_id, group, bit, rstyle, seed, walls, lattice_units=True):
        """walls: [(face 0-5, coordinate or None for EDGE, T, (vx, vy, vz), (ax, ay, az))]."""
        super().__init__(fix_id, group, bit, walls, lattice_units)
        self.rstyle = rstyle
        if seed > 900000000:
            raise MdgpuError("Invalid seed for Marsaglia random # generator")
        # RanMars's state, its saved gaussian deviate and the device's error slot; it
        # advances on the backend and persists across runs, as LAMMPS's
        vec = np.zeros(STATE_SIZE)
        vec[:101] = RanMars(seed).vec
        self.rng = Values(vec)

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        if len(args) < 5:
            raise MdgpuError(ILLEGAL)
        rstyle = args[0]
        if rstyle not in STYLES:
            raise MdgpuError(ILLEGAL)
        seed = parse.integer(args[1], "seed")
        if seed <= 0:
            raise MdgpuError("Random seed must be a positive number")
        nval = STYLES[rstyle]
        walls, lattice_units = [], True
        k = 2
        while k < len(args):
            word = args[k]
            if word in FACES:
                if k + 2 + nval > len(args):
                    raise MdgpuError(ILLEGAL)
                face = FACES.index(word)
                if any(w[0] == face for w in walls):
                    raise MdgpuError("Fix wall/reflect/stochastic command wall defined twice")
                arg = args[k + 1]
                coord = None if arg == "EDGE" else parse.number(arg)
                temp = parse.number(args[k + 2])
                vel, accom = [], []
                for d in range(3):  # LAMMPS's order of reading and checking
                    vel.append(parse.number(args[k + 3 + d]))
                    if vel[d] != 0.0 and d == face // 2:
                        raise MdgpuError("The wall velocity must be tangential")
                    if rstyle == "ccl":
                        accom.append(parse.number(args[k + 6 + d]))
                    else:
                        accom.append(parse.number(args[k + 6]) if rstyle == "maxwell" else 0.0)
                walls.append((face, coord, temp, tuple(vel), tuple(accom)))
                k += 2 + nval
            elif word == "units":
                if k + 2 > len(args) or args[k + 1] not in ("lattice", "box"):
                    raise MdgpuError(ILLEGAL)
                lattice_units = args[k + 1] == "lattice"
                k += 2
            else:
                raise MdgpuError(ILLEGAL)
        if not walls:
            raise MdgpuError("Illegal fix wall command")
        return cls(fix_id, group, bit, rstyle, seed, walls, lattice_units)

    def at_definition(self, sim, spacing):
        """LAMMPS's checks when the fix is defined; EDGE is the box face now."""
        box = sim.state.box
        if box.triclinic:
            raise MdgpuError("Fix wall/reflect/stochastic cannot be used with triclinic simulation box")
        for face, *_ in self.walls:
            if box.periodic[face // 2]:
                raise MdgpuError("Cannot use fix wall/reflect/stochastic in periodic dimension")
        # (in 2-D z is periodic, so z walls were refused above, as LAMMPS's first check does)
        self.coords = wall_coords(box, self.walls, spacing, self.lattice_units)

    def setup(self, sim):
        be, u = sim.backend, sim.units
        style = ("diffusive", "maxwell", "ccl").index(self.rstyle)
        self._walls = [(style, face // 2, face % 2,
                        be.scalars([coord, u.boltz * temp, u.mvv2e, *vel, *accom]))
                       for (face, _, temp, vel, accom), coord in zip(self.walls, self.coords)]
        self.mass = be.scalars(sim.state.mass)
        self.rng = be.scalars(self.rng.values())
        self._stream_ids = None

    def _refresh_slots(self, sim):
        """The id -> slot table (mdgpu.fix._stream_slots)."""
        refresh_slots(self, sim)

    def post_integrate(self, sim):
        self._refresh_slots(sim)
        for wall in self._walls:
            code = sim.backend.group_reflect_stochastic(sim.state, self.slots, len(self._stream_ids), self.rng,
                                                        self.mass, wall)
            if code:
                raise MdgpuError(ERRORS[code])
