"""``region ID cone|ellipsoid|union|intersect ...``: the parsing of LAMMPS's RegCone,
RegEllipsoid, RegUnion and RegIntersect (their arguments, lattice scaling and refusals). The
shapes themselves are mdgpu.lammps.region's; keywords side and units as the other styles
(cmd_region's _region_options), move/rotate/open refused there."""
from __future__ import annotations

import numpy as np

from ...errors import MdgpuError, NotSupportedError
from ..min_output import fmt_number
from ..region import CompoundRegion, ConeRegion, EllipsoidRegion
from .common import _finite, _int

BIG = 1.0e20  # LAMMPS's INF for a cone end (a finite stand-in: the radius formula stays finite)
MISSING = "Illegal region command: missing argument(s)"


class RegionShapes:
    # style -> the method that builds the Region from the command's words
    REGION_SHAPES = {"cone": "_region_cone", "ellipsoid": "_region_ellipsoid", "union": "_region_compound",
                     "intersect": "_region_compound"}

    def _region_scale(self, units):
        return np.ones(3) if units == "box" else self._lattice_scale("region")

    def _region_cone(self, rid, args):
        """``region ID cone x|y|z c1 c2 radlo radhi lo hi``: c1, c2 scale with the lattice
        spacings of the two other dimensions, both radii with the first of them, lo/hi with the
        axis's; lo may be INF (-1e20) or EDGE, hi INF (1e20). Kept LAMMPS quirks (so the same
        input selects the same atoms): lo EDGE makes hi the box's upper bound whatever hi says,
        and a y axis's hi INF is the box's upper bound too."""
        if len(args) < 9:
            raise MdgpuError(MISSING)
        opts = args[9:]
        for k in range(len(opts) - 1):
            if opts[k] == "open" and opts[k + 1].lstrip("+").isdigit() and 3 < int(opts[k + 1]) <= 6:
                raise MdgpuError(f"Illegal region cone open face: {int(opts[k + 1])}")
        units, inside = self._region_options(opts)
        if args[2] not in ("x", "y", "z"):
            raise MdgpuError(f"Illegal region cone axis: {args[2]}")
        axis = "xyz".index(args[2])
        others = [d for d in range(3) if d != axis]
        scale = self._region_scale(units)
        c1 = _finite(args[3], "cone centre") * scale[others[0]]
        c2 = _finite(args[4], "cone centre") * scale[others[1]]
        radlo = _finite(args[5], "cone radius") * scale[others[0]]
        radhi = _finite(args[6], "cone radius") * scale[others[0]]
        lo_word, hi_word = args[7], args[8]
        if lo_word in ("INF", "EDGE"):
            blo, _ = self._cone_box_bounds()
            lo = -BIG if lo_word == "INF" else float(blo[axis])
        else:
            lo = _finite(lo_word, "cone lo") * scale[axis]
        if hi_word == "INF" or lo_word == "EDGE":
            _, bhi = self._cone_box_bounds()
            hi = BIG if hi_word == "INF" and axis != 1 else float(bhi[axis])
        else:
            hi = _finite(hi_word, "cone hi") * scale[axis]
        if radlo < 0.0:
            raise MdgpuError("Illegal lower radius in region cone command")
        if radhi < 0.0:
            raise MdgpuError("Illegal upper radius in region cone command")
        if radlo == 0.0 and radhi == 0.0:
            raise MdgpuError("Illegal radius in region cone command")
        if hi <= lo:
            raise MdgpuError("Illegal cone length in region cone command")
        return ConeRegion(rid, axis, c1, c2, radlo, radhi, lo, hi, inside)

    def _cone_box_bounds(self):
        """The box's lo/hi (a triclinic box's bounding box), for a cone's INF/EDGE."""
        st = self.sim.state
        if st is None:
            raise MdgpuError("Cannot use region INF or EDGE when box does not exist")
        return st.box.bounds

    def _region_ellipsoid(self, rid, args):
        """``region ID ellipsoid x y z a b c``: the centre and a, b, c scale with the x, y, z
        lattice spacings. Variable (v_) centre or axes are refused."""
        if len(args) < 8:
            raise MdgpuError(MISSING)
        units, inside = self._region_options(args[8:])
        if any(w.startswith("v_") for w in args[2:8]):
            raise NotSupportedError("region ellipsoid with a variable centre or axis is not supported by mdgpu")
        scale = self._region_scale(units)
        center = [_finite(args[2 + d], "ellipsoid centre") * scale[d] for d in range(3)]
        axes = [_finite(args[5 + d], "ellipsoid axis") * scale[d] for d in range(3)]
        for name, v in zip("abc", axes):
            if v < 0.0:
                raise MdgpuError(f"Illegal region ellipsoid {name}: {fmt_number(v)}")
        return EllipsoidRegion(rid, center, axes, dimension=self.sim.dimension, inside=inside)

    def _region_compound(self, rid, args):
        """``region ID union|intersect N id1 ... idN``: side applies to the combination, units
        has nothing to scale; the sub-regions must exist now (and at each later use)."""
        kind = args[1]
        if len(args) < 5:
            raise MdgpuError(f"Illegal region {kind} command: missing argument(s)")
        n = _int(args[2], f"region {kind} count")
        if n < 2:
            raise MdgpuError(f"Illegal region {kind} n: {n}")
        if len(args) < n + 3:
            raise MdgpuError(MISSING)
        opts = args[n + 3:]
        if "move" in opts or "rotate" in opts:
            raise MdgpuError("Region union or intersect cannot be dynamic")
        _units, inside = self._region_options(opts)
        ids = args[3:3 + n]
        for sid in ids:
            if sid not in self.regions:
                raise MdgpuError(f"Region {kind} region {sid} does not exist")
        return CompoundRegion(rid, kind, ids, self.regions, inside)
