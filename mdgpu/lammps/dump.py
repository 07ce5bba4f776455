"""Trajectory writers in LAMMPS's ``dump atom``, ``dump custom`` and ``dump dcd`` formats.

``dump custom`` columns are atom attributes or references: ``c_ID`` / ``c_ID[i]`` (a per-atom
compute's vector or column i), ``f_ID`` / ``f_ID[i]`` (a fix with per-atom values: its
``peratom_flag`` and ``peratom(sim)``), ``v_name`` (an atom-style variable, where the
variables offer ``evaluate_atom``). A dump asks, through ``demand_at``, for what its computes
need from the force evaluation on the steps it writes, and only those.
"""
from __future__ import annotations

import operator
import os
import re
import struct
import time

import numpy as np

from .. import parse
from ..compute.base import NOTHING
from ..errors import MdgpuError, NotSupportedError

CUSTOM_FIELDS = ("id", "type", "mass", "x", "y", "z", "xs", "ys", "zs", "xu", "yu", "zu",
                 "ix", "iy", "iz", "vx", "vy", "vz", "fx", "fy", "fz")
INT_FIELDS = {"id", "type", "ix", "iy", "iz"}


class Dump:
    """Base: ``every`` steps to ``path``; ``sort_id`` orders atoms by id (dump_modify sort id)."""

    style = "base"

    def __init__(self, dump_id, every, path, protect=()):
        if every <= 0:
            raise MdgpuError(f"dump interval must be a positive integer, got {every}")
        for p in protect:
            if os.path.exists(path) and os.path.samefile(path, p):
                raise MdgpuError(f"dump file {path} is an input file; refusing to overwrite it")
        self.id, self.every, self.path = dump_id, every, path
        self.sort_id = False
        self.bit = 1  # group mask bit (1 = all)
        self.last_step = None
        self.first = False  # dump_modify first yes: also the first set-up step, whatever N
        self._fp = None

    def due(self, step: int) -> bool:
        # A run's set-up step repeats the previous run's last step: write it once, as LAMMPS.
        if self.first and self.last_step is None:
            return True
        return step % self.every == 0 and step != self.last_step

    def _open(self, mode):
        if self._fp is None:
            try:
                self._fp = open(self.path, mode)
            except OSError as exc:
                raise MdgpuError(f"cannot open dump file {self.path}: {exc.strerror}") from None
        return self._fp

    def _order(self, state):
        idx = np.flatnonzero(state.in_group(self.bit)) if self.bit != 1 else np.arange(state.natoms)
        if self.sort_id:
            idx = idx[np.argsort(state.ids[idx], kind="stable")]
        return idx

    def close(self):
        if self._fp is not None:
            self._fp.close()
            self._fp = None


def _field(state, name, order):
    box = state.box
    L = box.lengths
    if name == "id":
        return state.ids[order]
    if name == "type":
        return state.types[order]
    if name == "mass":
        return state.per_atom_mass()[order]
    axis = "xyz".index(name[1]) if name[0] in "vfi" else "xyz".index(name[0])
    if name in ("x", "y", "z"):
        return state.x[order, axis]
    if name in ("xs", "ys", "zs"):
        return (state.x[order, axis] - box.lo[axis]) / L[axis]
    if name in ("xu", "yu", "zu"):
        return state.x[order, axis] + state.image[order, axis] * L[axis]
    if name in ("ix", "iy", "iz"):
        return state.image[order, axis]
    if name[0] == "v":
        return state.v[order, axis]
    return state.f[order, axis]


REFERENCE = re.compile(r"^([cfv])_([^\[\]]+)(?:\[(\d+|\*)\])?$")
THRESH_OPS = {"<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge,
              "==": operator.eq, "!=": operator.ne, "|^": lambda a, b: (a != 0) ^ (b != 0)}


def _find_fix(sim, fix_id):
    for fix in sim.fixes:
        if fix.id == fix_id:
            return fix
    raise MdgpuError(f"Could not find dump custom fix ID: {fix_id}")


class Column:
    """One ``dump custom`` column: an attribute, or a compute / fix / variable reference."""

    def __init__(self, word, sim):
        self.name = word
        m = REFERENCE.match(word)
        self.kind, self.ref, self.index = (None, None, None) if m is None else \
            (m.group(1), m.group(2), None if m.group(3) is None else int(m.group(3)))
        if self.kind is None:
            if word not in CUSTOM_FIELDS:
                raise MdgpuError(f"dump custom field {word} is not supported by mdgpu")
            return
        if self.kind == "v":
            if self.index is not None:
                raise MdgpuError(f"Invalid attribute {word} in dump custom command")
            if not hasattr(getattr(sim, "variables", None), "evaluate_atom"):
                raise NotSupportedError(f"dump custom {word}: atom-style variables are not supported by mdgpu")
            return
        if sim is None:
            raise MdgpuError(f"dump custom {word} needs the simulation")
        src = self.source(sim)
        what = "compute" if self.kind == "c" else "fix"
        if not getattr(src, "peratom_flag", False):
            raise MdgpuError(f"Dump custom {what} {self.ref} does not compute per-atom info")
        cols = getattr(src, "size_peratom_cols", 0)
        if self.index is None and cols:
            raise MdgpuError(f"Dump custom {what} {self.ref} does not calculate per-atom vector")
        if self.index is not None and not cols:
            raise MdgpuError(f"Dump custom {what} {self.ref} does not calculate per-atom array")
        if self.index is not None and not 1 <= self.index <= cols:
            raise MdgpuError(f"Dump custom {what} {self.ref} vector is accessed out-of-range")

    def source(self, sim):
        if self.kind == "c":
            comp = sim.computes.get(self.ref) if sim is not None else None
            if comp is None:
                raise MdgpuError(f"Could not find dump custom compute ID: {self.ref}")
            return comp
        return _find_fix(sim, self.ref)

    @property
    def integer(self):
        return self.kind is None and self.name in INT_FIELDS

    def demand(self, sim):
        return self.source(sim).demand if self.kind == "c" else NOTHING

    def values(self, sim, state, order):
        if self.kind is None:
            return _field(state, self.name, order)
        if self.kind == "v":
            return np.asarray(sim.variables.evaluate_atom(self.ref), dtype=np.float64)[order]
        vals = np.asarray(self.source(sim).peratom(sim))
        return vals[order] if self.index is None else vals[order, self.index - 1]


def expand_wildcards(fields, sim):
    """``c_ID[*]`` / ``f_ID[*]`` -> one column per column of the compute or fix (LAMMPS's)."""
    out = []
    for f in fields:
        m = REFERENCE.match(f)
        if m is None or m.group(3) != "*" or m.group(1) == "v":
            out.append(f)
            continue
        src = Column(f"{m.group(1)}_{m.group(2)}[1]", sim).source(sim) if m.group(1) == "f" else \
            (sim.computes.get(m.group(2)) if sim is not None else None)
        if src is None:
            raise MdgpuError(f"Could not find dump custom compute ID: {m.group(2)}")
        out.extend(f"{m.group(1)}_{m.group(2)}[{i}]" for i in range(1, max(getattr(src, "size_peratom_cols", 0), 1) + 1))
    return out


class TextDump(Dump):
    """``dump atom`` (id type xs ys zs) and ``dump custom`` with a field list."""

    def __init__(self, dump_id, every, path, fields, style, protect=(), sim=None):
        super().__init__(dump_id, every, path, protect)
        self.sim = sim
        fields = expand_wildcards(fields, sim)
        self.columns = [Column(f, sim) for f in fields]
        self.fields = list(fields)
        self.style = style
        self.formats = {}
        self.thresholds = []  # (column, comparison, value) of dump_modify thresh, all must hold

    def demand_at(self, sim, step):
        """What the force evaluation of ``step`` must tally for this dump's computes: only on
        the steps it writes (pe/atom costs nothing on the others)."""
        d = NOTHING
        if self.due(step):
            for c in self.columns:
                if c.kind == "c":
                    d = d | c.demand(sim)
        return d

    def add_threshold(self, attribute, op, value):
        """dump_modify thresh ATTRIBUTE OP VALUE (``thresh none`` clears: attribute None)."""
        if attribute is None:
            self.thresholds = []
            return
        if op not in THRESH_OPS:
            raise MdgpuError(f"Invalid dump_modify thresh operator {op}")
        v = parse.number(value)  # LAMMPS's numeric: 1_0, inf, nan refused
        self.thresholds.append((Column(attribute, self.sim), THRESH_OPS[op], v))

    def set_format(self, kind, fmt):
        """dump_modify format line|int|float: C-style formats, checked on a sample value."""
        try:
            if kind == "line":
                parts = fmt.split()
                if len(parts) != len(self.fields):
                    raise MdgpuError(f"format line needs {len(self.fields)} formats, got {len(parts)}")
                for p, c in zip(parts, self.columns):
                    p % (1 if c.integer else 1.5)
            else:
                fmt % (1 if kind == "int" else 1.5)
        except (TypeError, ValueError):
            raise MdgpuError(f"invalid dump format {fmt!r}") from None
        self.formats[kind] = fmt

    def write(self, state, step):
        self.last_step = step
        fp = self._open("w")
        order = self._order(state)
        for col, cmp, value in self.thresholds:
            order = order[cmp(col.values(self.sim, state, order), value)]
        box = state.box
        bounds = box.boundary_string
        head = [f"ITEM: TIMESTEP\n{step}\n", f"ITEM: NUMBER OF ATOMS\n{len(order)}\n",
                f"ITEM: BOX BOUNDS {bounds}\n"]
        for d in range(3):
            head.append(f"{box.lo[d]:-1.16e} {box.hi[d]:-1.16e}\n")
        head.append("ITEM: ATOMS " + " ".join(self.fields) + "\n")
        fp.write("".join(head))
        cols = [c.values(self.sim, state, order) for c in self.columns]
        if "line" in self.formats:
            fmts = self.formats["line"].split()
        else:
            fmts = [self.formats.get("int", "%d") if c.integer else self.formats.get("float", "%g")
                    for c in self.columns]
        if len(order):
            table = np.empty((len(order), len(cols)), dtype=object)
            for c, col in enumerate(cols):
                table[:, c] = col
            np.savetxt(fp, table, fmt=" ".join(fmts))
        fp.flush()


class DCDDump(Dump):
    """CHARMM/NAMD DCD: float32 wrapped coordinates, unit cell per frame, atoms in id order."""

    style = "dcd"

    def __init__(self, dump_id, every, path, dt, protect=()):
        super().__init__(dump_id, every, path, protect)
        self.sort_id = True
        self.dt = dt
        self.nframes = 0

    def _header(self, fp, natoms, step):
        icntrl = [0] * 20
        icntrl[0] = 0          # number of frames, updated after every frame
        icntrl[1] = step       # first step
        icntrl[2] = self.every  # steps between frames
        icntrl[3] = step       # last step, updated after every frame
        icntrl[10] = 1         # frames carry a unit cell
        icntrl[19] = 24        # CHARMM version the layout follows
        block = b"CORD" + struct.pack("<9i", *icntrl[:9]) + struct.pack("<f", self.dt) + \
            struct.pack("<10i", *icntrl[10:])
        fp.write(struct.pack("<i", 84) + block + struct.pack("<i", 84))
        title1 = b"Created by mdgpu".ljust(80)
        title2 = ("Created " + time.strftime("%Y-%m-%d %H:%M:%S")).encode().ljust(80)
        fp.write(struct.pack("<ii", 164, 2) + title1 + title2 + struct.pack("<i", 164))
        fp.write(struct.pack("<iii", 4, natoms, 4))

    def write(self, state, step):
        self.last_step = step
        fp = self._open("wb")
        order = self._order(state)
        n = len(order)
        if self.nframes == 0:
            self._header(fp, n, step)
        L = state.box.lengths
        # Unit cell as (A, cos gamma, B, cos beta, cos alpha, C), the form readers accept.
        cell = struct.pack("<6d", L[0], 0.0, L[1], 0.0, 0.0, L[2])
        fp.write(struct.pack("<i", 48) + cell + struct.pack("<i", 48))
        for d in range(3):
            fp.write(struct.pack("<i", 4 * n))
            fp.write(np.ascontiguousarray(state.x[order, d], dtype="<f4").tobytes())
            fp.write(struct.pack("<i", 4 * n))
        self.nframes += 1
        end = fp.tell()
        fp.seek(8)
        fp.write(struct.pack("<i", self.nframes))
        fp.seek(20)
        fp.write(struct.pack("<i", step))
        fp.seek(end)
        fp.flush()
