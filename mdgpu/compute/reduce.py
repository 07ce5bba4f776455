"""``compute ID GROUP reduce MODE INPUT ... [replace VEC1 VEC2 ...]`` and ``compute ID GROUP
reduce/region REGION MODE INPUT ...``: LAMMPS's reduction of per-atom quantities over the
group's atoms (and those inside the region): MODE sum min max ave sumsq avesq sumabs aveabs;
inputs are atom attributes (x y z vx vy vz fx fy fz), per-atom computes (c_ID, c_ID[I],
c_ID[*] wildcards), per-atom fixes (f_ID, f_ID[I]) and atom-style variables (v_name,
evaluated through ``sim.variables``, the front end's Variables). One input gives a scalar, several a
vector; sums are extensive (divided by the atom count in thermo with norm yes), the others
intensive (LAMMPS 22Jul2025: a vector's aveabs entries are sums, as its code gives).
``replace`` (min/max): entry VEC1 becomes input VEC1's value at the atom where
input VEC2 is extreme.

Evaluated on the host copy of the state (float64; the cuda backend's state is copied for
the steps a consumer asks), inputs taken in storage order.
"""
from __future__ import annotations

import re

import numpy as np

from ..errors import MdgpuError
from ..styles import compute_style
from ._peratom_refs import atom_variable, check_column, check_refs_exist, find_fix, peratom_source
from .base import NOTHING, Compute

MODES = ("sum", "sumsq", "sumabs", "min", "max", "ave", "avesq", "aveabs")
ATTRIBUTES = {"x": ("x", 0), "y": ("x", 1), "z": ("x", 2), "vx": ("v", 0), "vy": ("v", 1),
              "vz": ("v", 2), "fx": ("f", 0), "fy": ("f", 1), "fz": ("f", 2)}
REFERENCE = re.compile(r"^([cfv])_([A-Za-z0-9_]+)(?:\[([^\]]*)\])?$")
BIG = 1.0e20


def expand_wildcard(kind, rid, spec, ncols):
    """c_ID[*], c_ID[n*], c_ID[*m], c_ID[n*m] as LAMMPS's utils::expand_args: one input per
    column (1-based, bounds clamped to 1..ncols)."""
    lo, hi = spec.split("*", 1)
    a = int(lo) if lo else 1
    b = int(hi) if hi else ncols
    return [f"{kind}_{rid}[{k}]" for k in range(max(a, 1), min(b, ncols) + 1)]


class ComputeReduceBase(Compute):
    region = None
    style_name = "reduce"

    def __init__(self, compute_id, group, bit, mode, inputs, replace):
        super().__init__(compute_id, group, bit)
        self.mode, self.inputs, self.replace = mode, inputs, replace
        n = len(inputs)
        self.scalar_flag = n == 1
        self.vector_flag = n > 1
        self.size_vector = n if n > 1 else 0
        ext = mode in ("sum", "sumsq", "sumabs")
        self.extscalar = self.extvector = ext

    @classmethod
    def parse(cls, compute_id, group, bit, args, sim, region=None):
        name = cls.style_name
        if len(args) < 2:
            raise MdgpuError(f"Illegal compute {name} command")
        mode = args[0]
        if mode not in MODES:
            raise MdgpuError(f"Unknown compute {name} mode: {mode}")
        words, k = [], 1
        while k < len(args) and args[k] != "replace":
            words.append(args[k])
            k += 1
        pairs = []
        while k < len(args):
            if args[k] != "replace" or k + 3 > len(args):
                raise MdgpuError(f"Illegal compute {name} command")
            if mode not in ("min", "max"):
                raise MdgpuError(f"Compute {name} replace requires min or max mode")
            try:
                a, b = int(args[k + 1]) - 1, int(args[k + 2]) - 1
            except ValueError:
                raise MdgpuError(f"Illegal compute {name} command") from None
            if a == b:
                raise MdgpuError("Compute {} replace columns must be different")
            pairs.append((a, b))
            k += 3
        inputs = []
        for w in words:
            inputs += cls._input(w, sim, name)
        if not inputs:
            raise MdgpuError(f"Illegal compute {name} command")
        for a, b in pairs:
            if not (0 <= a < len(inputs) and 0 <= b < len(inputs)):
                raise MdgpuError(f"Illegal compute {name} replace command")
        self = cls(compute_id, group, bit, mode, inputs, dict(pairs))
        self.region = region
        return self

    @staticmethod
    def _input(word, sim, name):
        """The input (kind, id or attribute, column 0 = the whole vector) of one word,
        wildcards expanded; LAMMPS's checks on the compute or fix."""
        if word in ATTRIBUTES:
            return [("atom", word, 0)]
        m = REFERENCE.match(word)
        if m is None:
            raise MdgpuError(f"Unknown compute {name} keyword: {word}")
        kind, rid, spec = m.group(1), m.group(2), m.group(3)
        if kind == "v":
            atom_variable(sim, rid, f"compute {name}")
            if spec is not None:
                raise MdgpuError(f"Illegal compute {name} command")
            return [("v", rid, 0)]
        _, ncols, what = peratom_source(sim, kind, rid, f"compute {name}")
        if spec is not None and "*" in spec:
            if ncols == 0:
                raise MdgpuError(f"Illegal compute {name} argument: {word}")
            return [(kind, rid, k) for k in range(1, ncols + 1)
                    if f"{kind}_{rid}[{k}]" in expand_wildcard(kind, rid, spec, ncols)]
        col = 0
        if spec is not None:
            try:
                col = int(spec)
            except ValueError:
                raise MdgpuError(f"Illegal compute {name} command") from None
        check_column(what, col, ncols)
        return [(kind, rid, col)]

    @property
    def demand(self):
        d = NOTHING
        for kind, rid, _ in self.inputs:
            if kind == "c" and rid in getattr(self, "_sim_computes", {}):
                d = d | self._sim_computes[rid].demand
            elif kind == "v" and getattr(self, "_variables", None) is not None:
                d = d | self._variables.demand(rid)
        return d

    def init(self, sim):
        self._sim_computes = sim.computes
        self._variables = getattr(sim, "variables", None)
        check_refs_exist(sim, ((kind, rid) for kind, rid, _ in self.inputs), f"compute {self.style_name}")

    def _values(self, sim, inp):
        kind, rid, col = inp
        st = sim.state
        if kind == "atom":
            arr, d = ATTRIBUTES[rid]
            return np.asarray(getattr(st, arr)[:, d], dtype=np.float64)
        if kind == "c":
            vals = sim.computes[rid].peratom(sim)
        elif kind == "v":
            vals = sim.variables.evaluate_atom(rid)
        else:  # fixes name it peratom (ave/atom, store/state) or compute_peratom
            fix = find_fix(sim, rid)
            vals = fix.peratom(sim) if hasattr(fix, "peratom") else fix.compute_peratom(sim)
        vals = np.asarray(vals, dtype=np.float64)
        return vals[:, col - 1] if col else vals

    def _selection(self, sim):
        st = sim.state
        sel = st.in_group(self.bit)
        if self.region is not None:
            sel = sel & self.region.contains(st.x)
        return sel

    def _reduce_all(self, sim):
        self._sim_computes = sim.computes
        sim.backend.sync_to_host(sim.state)
        sel = self._selection(sim)
        count = int(sel.sum())
        cols = [self._values(sim, inp)[sel] for inp in self.inputs]
        out = np.zeros(len(cols))
        where = {}
        for m, v in enumerate(cols):
            out[m], where[m] = self._one(v)
        for a, b in self.replace.items():
            if where[b] is not None:
                out[a] = cols[a][where[b]]
        # LAMMPS 22Jul2025 divides aveabs by the count for a scalar only (its vector branch
        # leaves the sum of |values|): reproduced, as scripts read LAMMPS's numbers
        if count and (self.mode in ("ave", "avesq") or (self.mode == "aveabs" and self.scalar_flag)):
            out /= count
        return out

    def _one(self, v):
        mode = self.mode
        if mode in ("sum", "ave"):
            return float(v.sum()), None
        if mode in ("sumsq", "avesq"):
            return float((v * v).sum()), None
        if mode in ("sumabs", "aveabs"):
            return float(np.abs(v).sum()), None
        if len(v) == 0:
            return (BIG if mode == "min" else -BIG), None
        k = int(np.argmin(v) if mode == "min" else np.argmax(v))
        return float(v[k]), k

    def compute_scalar(self, sim):
        return float(self._reduce_all(sim)[0])

    def compute_vector(self, sim):
        return self._reduce_all(sim)


@compute_style("reduce")
class ComputeReduce(ComputeReduceBase):
    @classmethod
    def from_args(cls, compute_id, group, bit, args, sim):
        return cls.parse(compute_id, group, bit, args, sim)


@compute_style("reduce/region")
class ComputeReduceRegion(ComputeReduceBase):
    style_name = "reduce/region"

    @classmethod
    def from_args(cls, compute_id, group, bit, args, sim):
        if not args:
            raise MdgpuError("Illegal compute reduce/region command")
        region = getattr(sim, "regions", {}).get(args[0])
        if region is None:
            raise MdgpuError(f"Region {args[0]} for compute reduce/region does not exist")
        return cls.parse(compute_id, group, bit, args[1:], sim, region=region)
