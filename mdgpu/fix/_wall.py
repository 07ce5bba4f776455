"""What fix wall/lj93, wall/lj126, wall/lj1043 and wall/harmonic share (LAMMPS's FixWall):
``face coord epsilon sigma cutoff`` per wall (face xlo xhi ylo yhi zlo zhi; coord EDGE, the box
face when the fix is defined, or a number in lattice spacings by default), keywords ``units
lattice|box``, ``fld no``, ``pbc yes|no``. After the pair forces (post_force, and at set-up) each
wall in turn pushes the group's atoms within its cutoff along its normal; the formulas are
mdgpu.wallmath's. f_ID is the total wall energy (compute_scalar), f_ID[m] the force on wall m
(compute_vector); with ``fix_modify ID energy yes`` the energy enters pe, with ``fix_modify ID
virial yes`` each wall's virial sum fwall delta enters the pressure on its normal component
(LAMMPS's v_tally(dim, i, vn)), both off by default. The virial is evaluated when the pressure
reads it (:meth:`virial`), at the positions of the step's forces, on the backend.

An atom on or behind a wall is LAMMPS's error "Particle on or inside fix wall surface": at once
on host backends; on cuda when the wall sums are next read (f_ID, the next set-up).
"""
from __future__ import annotations

import numpy as np

from .. import parse
from ..backends.base import Values
from ..errors import MdgpuError, NotSupportedError
from numba import njit

from ..wallmath import wall_coefficients, wall_terms
from ._wall_faces import FACES, new_face, wall_coords
from .base import Fix


BAROSTATS = ("npt", "nph", "press/berendsen", "box/relax")


def refuse_virial_with_barostat(fix, sim):
    """A barostat's pressure (on the device, from the pair virial) leaves out fix virials, which
    LAMMPS's includes: refused rather than run with another pressure."""
    if not getattr(fix, "thermo_virial", False):
        return
    for other in sim.fixes:
        if other.style in BAROSTATS:
            raise NotSupportedError(f"fix_modify virial yes of fix {fix.style} with fix {other.style} is not "
                                    "supported by mdgpu")


class FixWallBase(Fix):
    # fix_modify energy yes puts compute_scalar into pe (off by default, as LAMMPS)
    energy_global_flag = True
    thermo_energy = False
    # fix_modify virial yes puts virial() into the pressure (off by default, as LAMMPS)
    virial_global_flag = True
    thermo_virial = False
    # f_ID (energy) and f_ID[m] (force on wall m) are extensive, as LAMMPS's
    extscalar = True
    extvector = True

    @property
    def size_vector(self):
        return len(self.walls)

    wall_style = -1  # mdgpu.wallmath style code of the subclass
    conserves_energy = False  # the wall energy is not part of pe

    def __init__(self, fix_id, group, bit, walls, lattice_units=True, pbc=False):
        """walls: [(face 0-5, coord or None for EDGE, epsilon, sigma, cutoff)]."""
        super().__init__(fix_id, group, bit)
        self.walls, self.lattice_units, self.pbc = list(walls), lattice_units, pbc
        self.coords = None
        self.sc = Values(np.zeros(3 * len(self.walls)))

    @classmethod
    def usage(cls):
        return f"fix ID GROUP {cls.style} face coord epsilon sigma cutoff ... [units lattice|box] [pbc yes|no]"

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        usage = cls.usage()
        walls, lattice_units, pbc = [], True, False
        k = 0
        while k < len(args):
            word = args[k]
            if word in FACES:
                if k + 5 > len(args):
                    raise MdgpuError(f"missing values for wall {word} (usage: {usage})")
                face = new_face(word, walls, "fix wall")
                for a in args[k + 1:k + 5]:
                    if a.startswith("v_"):
                        raise NotSupportedError(f"fix {cls.style} with a variable ({a}) is not supported by mdgpu")
                coord = None if args[k + 1] == "EDGE" else parse.finite(args[k + 1], f"wall {word} coordinate")
                eps, sigma, cutoff = (parse.finite(a, f"wall {word} {what}")
                                      for a, what in zip(args[k + 2:k + 5], ("epsilon", "sigma", "cutoff")))
                walls.append((face, coord, eps, sigma, cutoff))
                k += 5
            elif word in ("units", "fld", "pbc"):
                if k + 2 > len(args):
                    raise MdgpuError(f"missing value for keyword {word} (usage: {usage})")
                value = args[k + 1]
                if word == "units":
                    if value not in ("lattice", "box"):
                        raise MdgpuError(f"expected lattice or box for units (usage: {usage})")
                    lattice_units = value == "lattice"
                elif word == "fld":
                    if parse.yesno(value, "fld"):
                        raise NotSupportedError(f"fix {cls.style} keyword fld yes is not supported by mdgpu")
                else:
                    pbc = parse.yesno(value, "pbc")
                k += 2
            else:
                raise MdgpuError(f"unknown keyword {word} (usage: {usage})")
        if not walls:
            raise MdgpuError(f"fix {cls.style} needs at least one wall (usage: {usage})")
        if any(w[4] <= 0.0 for w in walls):
            raise MdgpuError("Fix wall cutoff <= 0.0")
        return cls(fix_id, group, bit, walls, lattice_units, pbc)

    def at_definition(self, sim, spacing):
        """LAMMPS's checks and scaling when the fix is defined."""
        box = sim.state.box
        if box.triclinic:
            raise NotSupportedError(f"fix {self.style} in a triclinic box is not supported by mdgpu")
        for face, *_ in self.walls:
            if face >= 4 and box.dimension == 2:
                raise MdgpuError("Cannot use fix wall zlo/zhi for a 2d simulation")
        if not self.pbc:
            for face, *_ in self.walls:
                if box.periodic[face // 2]:
                    raise MdgpuError("Cannot use fix wall in periodic dimension")
        self.coords = wall_coords(box, self.walls, spacing, self.lattice_units)

    def setup(self, sim):
        refuse_virial_with_barostat(self, sim)
        be = sim.backend
        self.coeff = [be.scalars(wall_coefficients(self.wall_style, eps, sigma, cut))
                      for _, _, eps, sigma, cut in self.walls]
        self.sc = be.scalars(np.zeros(3 * len(self.walls)))
        self.post_force(sim)

    def post_force(self, sim):
        be, st = sim.backend, sim.state
        for m, ((face, _, _, _, cutoff), coord) in enumerate(zip(self.walls, self.coords)):
            dim, hi = divmod(face, 2)
            be.group_wall(st, self.bit, self.wall_style, dim, 1.0 if hi else -1.0, coord, self.coeff[m], cutoff,
                          self.sc, 3 * m)
        if self.sc.on_host:
            self._check(self.sc.data)

    def _check(self, s):
        if any(s[3 * m + 2] != 0.0 for m in range(len(self.walls))):
            raise MdgpuError("Particle on or inside fix wall surface")

    def compute_scalar(self, sim=None):
        """Total energy of the walls with the group's atoms (energy units)."""
        s = self.sc.values()
        self._check(s)
        e = 0.0
        for m in range(len(self.walls)):
            e += s[3 * m]
        return float(e)

    def compute_vector(self, i, sim=None):
        """Force on wall i (force units), LAMMPS's sign convention."""
        s = self.sc.values()
        self._check(s)
        return float(s[3 * i + 1])

    def virial(self, sim):
        """The walls' virial (xx yy zz xy xz yz, energy units) at the current positions: the
        sum of fwall delta of each wall on its normal component."""
        be = sim.backend
        vsc = getattr(self, "_vsc", None)
        if vsc is None or getattr(self, "_vsc_backend", None) is not be:
            self._vsc = vsc = be.scalars(np.zeros(max(len(self.walls), 1)))
            self._vsc_backend = be
        for m, ((face, _, _, _, cutoff), coord) in enumerate(zip(self.walls, self.coords)):
            dim, hi = divmod(face, 2)
            be.group_wall_virial(sim.state, self.bit, self.wall_style, dim, 1.0 if hi else -1.0, coord,
                                 self.coeff[m], cutoff, vsc, m)
        s = vsc.values()
        w = np.zeros(6)
        for m, (face, *_) in enumerate(self.walls):
            w[face // 2] += s[m]
        return w

    def virial_peratom(self, sim):
        """Per-atom virial (N x 6, storage order, host state): fwall delta on the normal
        component of each wall (LAMMPS's vatom of v_tally(dim, i, vn))."""
        st = sim.state
        out = np.zeros((st.natoms, 6))
        for m, ((face, _, eps, sigma, cutoff), coord) in enumerate(zip(self.walls, self.coords)):
            dim, hi = divmod(face, 2)
            c = wall_coefficients(self.wall_style, eps, sigma, cutoff)
            _wall_virial_atoms(st.x, st.mask, int(self.bit), int(self.wall_style), int(dim), 1.0 if hi else -1.0,
                               float(coord), c, float(cutoff), out)
        return out


@njit(cache=True)
def _wall_virial_atoms(x, mask, bit, style, dim, side, coord, c, cutoff, out):
    for i in range(x.shape[0]):
        if (mask[i] & bit) == 0:
            continue
        delta = x[i, dim] - coord if side < 0.0 else coord - x[i, dim]
        if delta >= cutoff or delta <= 0.0:
            continue
        fwall, e = wall_terms(style, delta, c)
        out[i, dim] += fwall * delta
