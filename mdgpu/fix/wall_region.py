"""``fix ID GROUP wall/region regionID lj93|lj126|lj1043|harmonic epsilon sigma cutoff`` (or
``morse epsilon alpha sigma cutoff``): the surface of a region as a wall (LAMMPS's fix
wall/region): every atom of the group must be inside the region (outside it for ``side out``);
each part of the surface within the cutoff pushes it away with the flat-wall interaction of
that style (mdgpu.wallmath; morse in mdgpu.regionwall), after the pair forces (post_force, at
set-up and in minimize). f_ID is the wall energy (fix_modify energy yes adds it to pe),
f_ID[1..3] the force on the wall. Regions: block, sphere, cylinder, prism, plane, cone, side in or
out (mdgpu.regionwall), and union / intersect of those on the host backends
(mdgpu.regionwall_compound); an atom on the wrong side is LAMMPS's error, at once on host backends and
when the wall sums are next read on cuda. colloid needs per-atom radii, which atom_style atomic
has not: LAMMPS's error.
"""
from __future__ import annotations

import numpy as np

from .. import parse
from .. import regionwall as rw
from ..backends.base import Values
from ..errors import MdgpuError, NotSupportedError
from ..styles import fix_style
from ..wallmath import HARMONIC, LJ93, LJ126, LJ1043, wall_coefficients
from ..regionwall_compound import compound_parameters, cone_parameters
from .base import Fix

STYLES = {"lj93": LJ93, "lj126": LJ126, "lj1043": LJ1043, "harmonic": HARMONIC, "morse": rw.MORSE,
          "colloid": -1}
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

    def __init__(self, fix_id, group, bit, region_id, style, epsilon, sigma, cutoff, alpha=0.0):
        super().__init__(fix_id, group, bit)
        self.region_id, self.wall_style = region_id, style
        self.epsilon, self.sigma, self.cutoff, self.alpha = epsilon, sigma, cutoff, alpha
        self.sc = Values(np.zeros(5))
        self.q = None

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        if len(args) < 5:
            raise MdgpuError("Illegal fix wall/region command: missing argument(s)")
        region_id, style = args[0], args[1]
        if style not in STYLES:
            raise MdgpuError(f"Unknown fix wall/region style {style}")
        if style == "morse":
            if len(args) != 6:
                raise MdgpuError("Illegal fix wall/region morse command")
            eps, alpha, sigma, cutoff = (parse.finite(a) for a in args[2:6])
        else:
            if len(args) != 5:
                raise MdgpuError("Illegal fix wall/region command")
            (eps, sigma, cutoff), alpha = (parse.finite(a) for a in args[2:5]), 0.0
        if cutoff <= 0.0:
            raise MdgpuError("Fix wall/region cutoff <= 0.0")
        return cls(fix_id, group, bit, region_id, STYLES[style], eps, sigma, cutoff, alpha)

    def at_definition(self, sim, spacing=None):
        self._params(sim)

    def _params(self, sim):
        region = getattr(sim, "regions", {}).get(self.region_id)
        if region is None:
            raise MdgpuError(f"Region {self.region_id} for fix wall/region does not exist")
        if self.wall_style == -1:  # colloid: refused at set-up (LAMMPS's init), see setup
            return None
        if self.wall_style == rw.MORSE:
            coeff = rw.morse_coefficients(self.epsilon, self.alpha, self.sigma, self.cutoff)
        else:
            coeff = wall_coefficients(self.wall_style, self.epsilon, self.sigma, self.cutoff)
        if type(region).__name__ == "CompoundRegion":
            q = compound_parameters(region, lambda sub, inside: self._shape_params(sub, inside, coeff))
        else:
            q = self._shape_params(region, region.inside, coeff)
        self.q = q
        return q

    def _shape_params(self, region, inside, coeff):
        """The mdgpu.regionwall parameters of one (not compound) region, with side ``inside``."""
        common = (inside, self.wall_style, self.cutoff, coeff)
        kind = type(region).__name__  # the region classes live in the LAMMPS layer: by name
        if kind == "BlockRegion":
            q = rw.region_parameters(rw.BLOCK, *common, lo=region.lo, hi=region.hi)
        elif kind == "SphereRegion":
            q = rw.region_parameters(rw.SPHERE, *common, center=region.center, radius=region.radius)
        elif kind == "CylinderRegion":
            q = rw.region_parameters(rw.CYLINDER, *common, lo=(region.lo, 0.0, 0.0), hi=(region.hi, 0.0, 0.0),
                                     center=tuple(region.c), radius=region.radius, axis=region.axis)
        elif kind == "PrismRegion":
            q = rw.region_parameters(rw.PRISM, *common, lo=region.lo, hi=region.hi,
                                     tilt=(region.xy, region.xz, region.yz), hinv=region.hinv)
        elif kind == "PlaneRegion":
            q = rw.region_parameters(rw.PLANE, *common, center=region.point, normal=region.normal)
        elif kind == "ConeRegion":
            q = cone_parameters(region, inside, common)
        else:
            name = kind[:-6].lower()
            raise NotSupportedError(f"fix wall/region with a{'n' if name[0] in 'aeiou' else ''} {name} region is not "
                                    "supported by mdgpu")
        return q

    def setup(self, sim):
        if self.wall_style == -1:
            raise MdgpuError("Fix wall/region colloid requires atom attribute radius")
        be = sim.backend
        q = self._params(sim)
        self.sc = be.scalars(np.zeros(5))
        if q.ndim == 2 and not self.sc.on_host:
            raise NotSupportedError("fix wall/region with a union or intersect region on the cuda backend is not "
                                    "supported by mdgpu")
        self.qv = be.scalars(q)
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
