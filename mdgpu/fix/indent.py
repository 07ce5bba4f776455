"""``fix ID GROUP indent K sphere|cylinder|cone|plane ... [side in|out] [units lattice|box]``:
LAMMPS's indenter. An atom overlapping the indenter by dr (< 0) gets the force K dr^2
pushing it out (sphere: ``x y z R``; cylinder: ``dim c1 c2 R``; cone: ``dim c1 c2 Rlo Rhi lo
hi``; plane: ``dim pos lo|hi``), after the pair forces (post_force, at set-up and in minimize
as LAMMPS's). Any geometric value may be an equal-style variable ``v_name``, evaluated every
step (units lattice scales only the numbers, as LAMMPS). f_ID is the energy sum K/3 |dr|^3
(the cone's, as LAMMPS's, -K/3 dr^3; fix_modify energy yes adds it to pe), f_ID[1..3] the
force on the indenter. Orthogonal or triclinic boxes (the centre remapped and separations
minimum-imaged as LAMMPS's Domain does).

The parameters (mdgpu.indentmath layout) live on the backend; a moving indenter re-uploads
its 25 numbers on each step (its variables are evaluated on the host, as the script's are).
"""
from __future__ import annotations

import numpy as np

from .. import indentmath as im
from .. import parse
from ..backends.base import Values
from ..errors import MdgpuError
from ..styles import fix_style
from .base import Fix

ILLEGAL = "Illegal fix indent command"


def _fmt(x):
    """A double as LAMMPS's fmt "{}" prints it (shortest round trip, no trailing .0)."""
    s = repr(float(x))
    return s[:-2] if s.endswith(".0") else s


def _value(word):
    """A number, or ("v", name) for an equal-style variable."""
    if word.startswith("v_"):
        return ("v", word[2:])
    return parse.finite(word, "fix indent argument")


@fix_style("indent")
class FixIndent(Fix):
    in_minimize = True
    energy_global_flag = True
    thermo_energy = False
    scalar_flag = vector_flag = True
    size_vector = 3
    extscalar = extvector = True
    global_freq = 1

    def __init__(self, fix_id, group, bit, k, geom, values, cdim=0, planeside=-1, outside=True, lattice=True):
        super().__init__(fix_id, group, bit)
        self.k, self.geom, self.values = float(k), geom, dict(values)
        self.cdim, self.planeside, self.outside, self.lattice = cdim, planeside, outside, lattice
        self.sc = Values(np.zeros(4))
        self.p = None

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        if len(args) < 1:
            raise MdgpuError(f"{ILLEGAL}: missing argument(s)")
        k = parse.number(args[0])  # a number, as LAMMPS (no variable K)
        if k < 0.0:
            raise MdgpuError(f"Illegal fix indent force constant: {_fmt(k)}")
        geom, values, cdim, planeside, outside, lattice = None, {}, 0, -1, True, True
        i, n = 1, len(args)
        while i < n:
            key = args[i]
            if key in ("sphere", "cylinder", "cone", "plane") and i > 1:
                # LAMMPS reads one geometry right after K; later words are options only
                raise MdgpuError(f"Unknown fix indent argument: {key}")
            if key in ("sphere", "cylinder", "cone", "plane", "units", "side"):
                if i + {"sphere": 5, "cylinder": 5, "cone": 8, "plane": 4}.get(key, 2) > n:
                    raise MdgpuError(f"Illegal fix indent {key} command: missing argument(s)")
            if key == "sphere":
                values = dict(zip(("x", "y", "z", "r"), (_value(a) for a in args[i + 1:i + 5])))
                geom = im.SPHERE
                i += 5
            elif key == "cylinder":
                if args[i + 1] not in ("x", "y", "z"):
                    raise MdgpuError(f"Unknown fix indent cylinder argument: {args[i + 1]}")
                cdim = "xyz".index(args[i + 1])
                names = [c for c in "xyz" if c != args[i + 1]]
                values = {names[0]: _value(args[i + 2]), names[1]: _value(args[i + 3]), "r": _value(args[i + 4])}
                geom = im.CYLINDER
                i += 5
            elif key == "plane":
                for word, ok in ((args[i + 1], ("x", "y", "z")), (args[i + 3], ("lo", "hi"))):
                    if word not in ok:
                        raise MdgpuError(f"Unknown fix indent plane argument: {word}")
                cdim = "xyz".index(args[i + 1])
                values = {"p": _value(args[i + 2])}
                planeside = -1 if args[i + 3] == "lo" else 1
                geom = im.PLANE
                i += 4
            elif key == "cone":
                if args[i + 1] not in ("x", "y", "z"):
                    raise MdgpuError(f"Unknown fix indent cone argument: {args[i + 1]}")
                cdim = "xyz".index(args[i + 1])
                names = [c for c in "xyz" if c != args[i + 1]] + ["rlo", "rhi", "lo", "hi"]
                values = dict(zip(names, (_value(a) for a in args[i + 2:i + 8])))
                geom = im.CONE
                i += 8
            elif key in ("units", "side"):
                word = args[i + 1]
                if word not in (("box", "lattice") if key == "units" else ("in", "out")):
                    raise MdgpuError(f"Unknown fix indent {key} argument: {word}")
                if key == "units":
                    lattice = word == "lattice"
                else:
                    outside = word == "out"
                i += 2
            else:
                raise MdgpuError(f"Unknown fix indent argument: {key}")
        if geom is None:
            raise MdgpuError(ILLEGAL)
        return cls(fix_id, group, bit, k, geom, values, cdim, planeside, outside, lattice)

    def at_definition(self, sim, spacing):
        """LAMMPS scales the numeric geometry by the lattice spacings when the fix is defined
        (R by the x spacing); variables are taken as they evaluate, in box units."""
        scale = dict.fromkeys(("x", "y", "z", "r", "p", "rlo", "rhi", "lo", "hi"), 1.0)
        if self.lattice:
            sx, sy, sz = (float(s) for s in spacing)
            axis = (sx, sy, sz)[self.cdim]  # the cone's radii and ends scale with its axis spacing
            scale = {"x": sx, "y": sy, "z": sz, "r": sx, "p": axis, "rlo": axis, "rhi": axis, "lo": axis,
                     "hi": axis}
        self.values = {key: (v if isinstance(v, tuple) else v * scale[key]) for key, v in self.values.items()}
        self.varflag = any(isinstance(v, tuple) for v in self.values.values())

    def _check_variables(self, sim):
        for v in self.values.values():
            if isinstance(v, tuple):
                vs = sim.variables
                if vs is None or not vs.exists(v[1]):
                    raise MdgpuError(f"Variable {v[1]} for fix indent does not exist")
                if not vs.is_equal_style(v[1]):
                    raise MdgpuError(f"Variable {v[1]} for fix indent is invalid style")

    def _get(self, sim, key):
        v = self.values[key]
        return float(sim.variables.equal(v[1])) if isinstance(v, tuple) else float(v)

    @staticmethod
    def _remap(box, ctr):
        """Domain::remap of a point: wrapped into the periodic box (in fractional coordinates,
        and back, in a triclinic box)."""
        per = [bool(c) for c in box.periodic]
        if box.triclinic:
            coord = [float(c) for c in box.x2lamda(np.array([ctr], dtype=np.float64))[0]]
            lo, hi = [0.0] * 3, [1.0] * 3
        else:
            coord = list(ctr)
            lo = [float(c) for c in box.lo]
            hi = [float(c) for c in box.hi]
        for d in range(3):
            if per[d]:
                prd = 1.0 if box.triclinic else hi[d] - lo[d]
                while coord[d] < lo[d]:
                    coord[d] += prd
                while coord[d] >= hi[d]:
                    coord[d] -= prd
                coord[d] = max(coord[d], lo[d])
        if box.triclinic:
            return [float(c) for c in box.lamda2x(np.array([coord], dtype=np.float64))[0]]
        return coord

    def _params(self, sim):
        """The indenter now (mdgpu.indentmath layout), its centre remapped into the box."""
        box = sim.state.box
        lo = [float(c) for c in box.lo]
        hi = [float(c) for c in box.hi]
        per = [bool(c) for c in box.periodic]
        p = np.zeros(im.NPARAM)
        p[im.GEOM], p[im.K], p[im.K3] = self.geom, self.k, self.k / 3.0
        p[im.OUTSIDE] = 1.0 if self.outside else 0.0
        p[im.CDIM] = self.cdim
        if self.geom == im.PLANE:
            p[im.PLANE_POS], p[im.PLANE_SIDE] = self._get(sim, "p"), self.planeside
        elif self.geom == im.CONE:
            rlo, rhi = self._get(sim, "rlo"), self._get(sim, "rhi")
            if rlo < 0.0:
                raise MdgpuError(f"Illegal fix indent cone lower radius: {_fmt(rlo)}")
            if rhi < 0.0:
                raise MdgpuError(f"Illegal fix indent cone high radius: {_fmt(rhi)}")
            clo, chi = self._get(sim, "lo"), self._get(sim, "hi")
            # LAMMPS's cone: its midpoint on the axis remapped, the ends kept about it
            ctr = [0.5 * (chi + clo) if d == self.cdim else self._get(sim, "xyz"[d]) for d in range(3)]
            ctr = self._remap(box, ctr)
            p[im.CTR:im.CTR + 3] = ctr
            p[im.RLO], p[im.RHI] = rlo, rhi
            p[im.CHI] = ctr[self.cdim] + 0.5 * (chi - clo)
            p[im.CLO] = ctr[self.cdim] - 0.5 * (chi - clo)
        else:
            ctr = [lo[d] if (self.geom == im.CYLINDER and d == self.cdim) else self._get(sim, "xyz"[d])
                   for d in range(3)]
            p[im.CTR:im.CTR + 3] = self._remap(box, ctr)
            p[im.RADIUS] = self._get(sim, "r")
            if p[im.RADIUS] < 0.0:
                kind = "sphere" if self.geom == im.SPHERE else "cylinder"
                raise MdgpuError(f"Illegal fix indent {kind} radius: {_fmt(p[im.RADIUS])}")
        p[im.PRD:im.PRD + 3] = [hi[d] - lo[d] for d in range(3)]
        p[im.PERIODIC:im.PERIODIC + 3] = [1.0 if c else 0.0 for c in per]
        if box.triclinic:
            p[im.TILT:im.TILT + 3] = (float(box.xy), float(box.xz), float(box.yz))
            p[im.TRICLINIC] = 1.0
        return p

    def _upload(self, sim):
        """The parameters on the backend, tagged with the geometry so a device backend picks
        its kernel without reading them back."""
        pv = sim.backend.scalars(self._params(sim))
        pv.indent_cone = self.geom == im.CONE
        return pv

    def setup(self, sim):
        if not hasattr(self, "varflag"):
            self.at_definition(sim, (1.0, 1.0, 1.0))  # built from Python: no lattice
        self._check_variables(sim)
        be = sim.backend
        self.sc = be.scalars(np.zeros(4))
        self.pv = self._upload(sim)
        self._moves = self.varflag or getattr(sim.state.box, "changing", False)
        self._apply(sim)

    def post_force(self, sim):
        if self._moves:
            self.pv = self._upload(sim)
        self._apply(sim)

    def _apply(self, sim):
        sim.backend.group_indent(sim.state, self.bit, self.pv, self.sc, 0)

    def compute_scalar(self, sim=None):
        """Energy of the indenter's interaction with the group (energy units)."""
        return float(self.sc.values()[0])

    def compute_vector(self, i, sim=None):
        """Component i of the force on the indenter (force units)."""
        return float(self.sc.values()[1 + i])
