"""``fix ID GROUP wall/region regionID lj93|lj126|lj1043|harmonic epsilon sigma cutoff``: the
surface of a region as a wall (LAMMPS's fix wall/region): every atom of the group must be inside
the region; each part of the surface within the cutoff pushes it inwards with the flat-wall
interaction of that style (mdgpu.wallmath), after the pair forces (post_force, at set-up and
in minimize). f_ID is the wall energy (fix_modify energy yes adds it to pe), f_ID[1..3] the
force on the wall. Regions: block (side in) and sphere (side in or out), mdgpu.regionwall;
an atom outside the region is LAMMPS's error, at once on host backends and when the wall sums
are next read on cuda.
"""
from __future__ import annotations

import numpy as np

from .. import parse
from .. import regionwall as rw
from ..backends.base import Values
from ..errors import MdgpuError, NotSupportedError
from ..styles import fix_style
from ..wallmath import HARMONIC, LJ93, LJ126, LJ1043, NCOEFF, wall_coefficients
from .base import Fix

STYLES = {"lj93": LJ93, "lj126": LJ126, "lj1043": LJ1043, "harmonic": HARMONIC}
OUTSIDE = "Particle outside surface of region used in fix wall/region"


@fix_style("wall/region")
class FixWallRegion(Fix):
    in_minimize = True
    energy_global_flag = True
    thermo_energy = False
    scalar_flag = vector_flag = True
    size_vector = 3
    extscalar = extvector = True
    global_freq = 1

    def __init__(self, fix_id, group, bit, region_id, style, epsilon, sigma, cutoff):
        super().__init__(fix_id, group, bit)
        self.region_id, self.wall_style = region_id, style
        self.epsilon, self.sigma, self.cutoff = epsilon, sigma, cutoff
        self.sc = Values(np.zeros(5))
        self.q = None

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        if len(args) < 5:
            raise MdgpuError("Illegal fix wall/region command: missing argument(s)")
        region_id, style = args[0], args[1]
        if style in ("morse", "colloid"):
            raise NotSupportedError(f"fix wall/region style {style} is not supported by mdgpu")
        if style not in STYLES:
            raise MdgpuError(f"Unknown fix wall/region style {style}")
        if len(args) != 5:
            raise MdgpuError("Illegal fix wall/region command")
        eps, sigma, cutoff = (parse.finite(a) for a in args[2:5])
        if cutoff <= 0.0:
            raise MdgpuError("Fix wall/region cutoff <= 0.0")
        return cls(fix_id, group, bit, region_id, STYLES[style], eps, sigma, cutoff)

    def at_definition(self, sim, spacing=None):
        self._params(sim)

    def _params(self, sim):
        region = getattr(sim, "regions", {}).get(self.region_id)
        if region is None:
            raise MdgpuError(f"Region {self.region_id} for fix wall/region does not exist")
        q = np.zeros(rw.NPARAM)
        q[rw.INTERIOR] = 1.0 if region.inside else 0.0
        kind = type(region).__name__
        if kind == "BlockRegion" and region.inside:
            q[rw.SHAPE] = rw.BLOCK
            q[rw.LO:rw.LO + 3] = region.lo
            q[rw.HI:rw.HI + 3] = region.hi
        elif kind == "SphereRegion":
            q[rw.SHAPE] = rw.SPHERE
            q[rw.CTR:rw.CTR + 3] = region.center
            q[rw.RADIUS] = region.radius
        else:
            side = "" if region.inside else " side out"
            raise NotSupportedError(f"fix wall/region with a {kind[:-6].lower()} region{side} is not supported by mdgpu")
        q[rw.STYLE], q[rw.CUTOFF] = self.wall_style, self.cutoff
        q[rw.COEFF:rw.COEFF + NCOEFF] = wall_coefficients(self.wall_style, self.epsilon, self.sigma, self.cutoff)
        self.q = q
        return q

    def setup(self, sim):
        be = sim.backend
        self.qv = be.scalars(self._params(sim))
        self.sc = be.scalars(np.zeros(5))
        self.post_force(sim)

    def post_force(self, sim):
        sim.backend.group_region_wall(sim.state, self.bit, self.qv, self.sc, 0)
        if self.sc.on_host:
            self._check(self.sc.data)

    @staticmethod
    def _check(s):
        if s[4] != 0.0:
            raise MdgpuError(OUTSIDE)

    def compute_scalar(self, sim=None):
        """Energy of the region wall with the group's atoms (energy units)."""
        s = self.sc.values()
        self._check(s)
        return float(s[0])

    def compute_vector(self, i, sim=None):
        """Component i of the force on the wall (force units)."""
        s = self.sc.values()
        self._check(s)
        return float(s[1 + i])
