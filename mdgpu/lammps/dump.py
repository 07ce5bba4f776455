"""Trajectory writers in LAMMPS's ``dump atom``, ``dump custom`` and ``dump dcd`` formats.

``dump custom`` columns are atom attributes or references: ``c_ID`` / ``c_ID[i]`` (a per-atom
compute's vector or column i), ``f_ID`` / ``f_ID[i]`` (a fix with per-atom values: its
``peratom_flag`` and ``peratom(sim)``), ``v_name`` (an atom-style variable, where the
variables offer ``evaluate_atom``). A dump asks, through ``demand_at``, for what its computes
need from the force evaluation on the steps it writes, and only those.
"""
from __future__ import annotations

import io
import operator
import os
import re
import struct
import time

import numpy as np

from .. import parse
from ..compute.base import NOTHING
from ..errors import MdgpuError, NotSupportedError, OutputError, os_reason
from ..signals import critical
from ..state import cell_parameters
from ..textout import is_input, open_output

CUSTOM_FIELDS = ("id", "type", "mass", "x", "y", "z", "xs", "ys", "zs", "xu", "yu", "zu",
                 "ix", "iy", "iz", "vx", "vy", "vz", "fx", "fy", "fz")
INT_FIELDS = {"id", "type", "ix", "iy", "iz"}


class Dump:
    """Base: ``every`` steps to ``path``; ``sort_id`` orders atoms by id (dump_modify sort id)."""

    style = "base"

    def __init__(self, dump_id, every, path, protect=()):
        if every <= 0:
            raise MdgpuError(f"dump interval must be a positive integer, got {every}")
        if is_input(path, protect):
            raise OutputError(f"dump file {path} is an input file; refusing to overwrite it")
        self.protect = protect  # checked again when the file opens (an input read since)
        self.id, self.every, self.path = dump_id, every, path
        self.sort_id = False
        self.bit = 1  # group mask bit (1 = all)
        self.last_step = None
        self.first = False  # dump_modify first yes: also the first set-up step, whatever N
        self._fp = None
        self._opened = False  # once written, a reopen (run after close()) appends

    def due(self, step: int) -> bool:
        # A run's set-up step repeats the previous run's last step: write it once, as LAMMPS.
        if self.first and self.last_step is None:
            return True
        return step % self.every == 0 and step != self.last_step

    def _open(self):
        if self._fp is None:
            # Unbuffered binary: a frame goes to the file in one piece or is taken back whole.
            # A run after close() keeps the frames written and adds to them (DCD's header
            # counts are rewritten in place, so it opens for update).
            mode = ("r+b" if self.style == "dcd" else "ab") if self._opened else "wb"
            self._fp = open_output(self.path, "dump", self.protect, mode, buffering=0)
            self._fp.seek(0, io.SEEK_END)
            self._opened = True
        return self._fp

    def _emit(self, data: bytes, patch=()):
        """Append one frame (``data``), then rewrite ``patch`` ((offset, bytes), a header's
        counts): signals wait until it is on disk; a failed write (disk full, file too large)
        takes the partial frame back and is a one-line error."""
        with critical():
            fp = self._open()
            start = fp.seek(0, io.SEEK_END)
            try:
                view = memoryview(data)
                while view:
                    n = fp.write(view)
                    view = view[n:]
                for offset, raw in patch:
                    fp.seek(offset)
                    fp.write(raw)
                fp.seek(0, io.SEEK_END)
            except OSError as exc:
                try:
                    os.ftruncate(fp.fileno(), start)
                except OSError:
                    pass
                raise OutputError(f"cannot write dump file {self.path}: {os_reason(exc)}") from None

    def _order(self, state):
        idx = np.flatnonzero(state.in_group(self.bit)) if self.bit != 1 else np.arange(state.natoms)
        if self.sort_id:
            idx = idx[np.argsort(state.ids[idx], kind="stable")]
        return idx

    def close(self):
        if self._fp is not None:
            fp, self._fp = self._fp, None
            try:
                fp.close()
            except OSError as exc:
                raise OutputError(f"cannot write dump file {self.path}: {os_reason(exc)}") from None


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
        if box.triclinic:  # scaled = lamda coordinates in a tilted box, as LAMMPS's
            return box.x2lamda(state.x[order])[:, axis]
        return (state.x[order, axis] - box.lo[axis]) / L[axis]
    if name in ("xu", "yu", "zu"):
        if box.triclinic:
            return state.unwrapped()[order, axis]
        return state.x[order, axis] + state.image[order, axis] * L[axis]
    if name in ("ix", "iy", "iz"):
        return state.image[order, axis]
    if name[0] == "v":
        return state.v[order, axis]
    return state.f[order, axis]


REFERENCE = re.compile(r"^([cfv])_([^\[\]]+)(?:\[(\d+|\*)\])?$")
CUSTOM = re.compile(r"^([id])(2?)_([A-Za-z0-9_]+?)(?:\[(\d+)\])?$")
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
        c = CUSTOM.match(word)
        if c is not None:  # a fix property/atom value: i_name d_name i2_name[k] d2_name[k]
            self.kind, self.ref, self.index = "custom", f"{c.group(1)}_{c.group(3)}", c.group(4)
            st = getattr(sim, "state", None)
            arr = None if st is None else st.custom.get(self.ref)
            if arr is None or (arr.ndim == 2) != bool(c.group(2)):
                raise MdgpuError(f"Could not find custom per-atom property ID: {c.group(3)}")
            if arr.ndim == 2 and (self.index is None or not 1 <= int(self.index) <= arr.shape[1]):
                raise MdgpuError(f"Invalid attribute {word} in dump custom command")
            return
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
        if self.kind == "custom":
            return self.ref.startswith("i_")
        return self.kind is None and self.name in INT_FIELDS

    def demand(self, sim):
        if self.kind == "custom":
            return NOTHING
        if self.kind == "v":
            vs = getattr(sim, "variables", None)
            return vs.demand(self.ref) if vs is not None else NOTHING
        return self.source(sim).demand if self.kind == "c" else NOTHING

    def values(self, sim, state, order):
        if self.kind is None:
            return _field(state, self.name, order)
        if self.kind == "custom":
            arr = state.custom.get(self.ref)
            if arr is None:  # unfixed since the dump was defined
                raise MdgpuError(f"Could not find custom per-atom property ID: {self.ref[2:]}")
            return arr[order] if self.index is None else arr[order, int(self.index) - 1]
        if self.kind == "v":
            vs = sim.variables
            if not vs.exists(self.ref):  # checked when written: LAMMPS's dump init
                raise MdgpuError(f"Could not find dump custom variable name {self.ref}")
            if not vs.is_atom_style(self.ref):
                raise MdgpuError(f"Dump custom variable {self.ref} is not atom-style variable")
            return np.asarray(vs.evaluate_atom(self.ref), dtype=np.float64)[order]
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
                if c.kind in ("c", "v"):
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
        order = self._order(state)
        for col, cmp, value in self.thresholds:
            order = order[cmp(col.values(self.sim, state, order), value)]
        box = state.box
        bounds = box.boundary_string
        head = [f"ITEM: TIMESTEP\n{step}\n", f"ITEM: NUMBER OF ATOMS\n{len(order)}\n"]
        if box.triclinic:
            # LAMMPS's triclinic header: the bounding box per dimension and one tilt each
            head.append(f"ITEM: BOX BOUNDS xy xz yz {bounds}\n")
            blo, bhi = box.bounds
            for d, t in enumerate((box.xy, box.xz, box.yz)):
                head.append(f"{blo[d]:-1.16e} {bhi[d]:-1.16e} {t:-1.16e}\n")
        else:
            head.append(f"ITEM: BOX BOUNDS {bounds}\n")
            for d in range(3):
                head.append(f"{box.lo[d]:-1.16e} {box.hi[d]:-1.16e}\n")
        head.append("ITEM: ATOMS " + " ".join(self.fields) + "\n")
        frame = io.StringIO()  # the whole frame first: the file only ever gets whole frames
        frame.write("".join(head))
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
            np.savetxt(frame, table, fmt=" ".join(fmts))
        self._emit(frame.getvalue().encode())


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
        order = self._order(state)
        n = len(order)
        frame = io.BytesIO()
        if self.nframes == 0:
            self._header(frame, n, step)
        # Unit cell as (A, cos gamma, B, cos beta, cos alpha, C), the form readers accept.
        box = state.box
        a, b, c, _, _, _ = cell_parameters(box)
        cos_alpha = (box.xy * box.xz + box.lengths[1] * box.yz) / (b * c)
        cell = struct.pack("<6d", a, box.xy / b, b, box.xz / c, cos_alpha, c)
        frame.write(struct.pack("<i", 48) + cell + struct.pack("<i", 48))
        for d in range(3):
            frame.write(struct.pack("<i", 4 * n))
            frame.write(np.ascontiguousarray(state.x[order, d], dtype="<f4").tobytes())
            frame.write(struct.pack("<i", 4 * n))
        nframes = self.nframes + 1
        # The header's frame count (offset 8) and last step (offset 20) follow every frame.
        self._emit(frame.getvalue(), ((8, struct.pack("<i", nframes)), (20, struct.pack("<i", step))))
        self.nframes = nframes


class LocalDump(Dump):
    """``dump local``: one line per entry of local computes (c_ID, c_ID[i]) and ``index``,
    LAMMPS's format (ITEM: NUMBER OF ENTRIES, ITEM: ENTRIES col ...; %g for values)."""

    style = "local"

    def __init__(self, dump_id, every, path, fields, protect=(), sim=None):
        super().__init__(dump_id, every, path, protect)
        self.sim, self.fields = sim, list(fields)
        self.columns = []
        for w in self.fields:
            if w == "index":
                self.columns.append(None)
                continue
            m = REFERENCE.match(w)
            if m is None or m.group(1) == "v" or m.group(3) == "*":
                raise MdgpuError(f"Invalid attribute {w} in dump local command")
            if m.group(1) == "f":
                raise NotSupportedError(f"dump local {w}: fixes with local values are not supported by mdgpu")
            comp = sim.computes.get(m.group(2))
            if comp is None:
                raise MdgpuError(f"Could not find dump local compute ID {m.group(2)}")
            if not getattr(comp, "local_flag", False):
                raise MdgpuError(f"Dump local compute {m.group(2)} does not compute local info")
            idx = None if m.group(3) is None else int(m.group(3))
            cols = comp.size_local_cols
            if idx is None and cols:
                raise MdgpuError(f"Dump local compute {m.group(2)} does not calculate local vector")
            if idx is not None and not cols:
                raise MdgpuError(f"Dump local compute {m.group(2)} does not calculate local array")
            if idx is not None and not 1 <= idx <= cols:
                raise MdgpuError(f"Dump local compute {m.group(2)} vector is accessed out-of-range")
            self.columns.append((m.group(2), idx))
        if all(c is None for c in self.columns):
            raise MdgpuError("Dump local attributes contain no compute or fix")

    def write(self, state, step):
        self.last_step = step
        sim = self.sim
        cols, n = [], None
        for c in self.columns:
            if c is None:
                cols.append(None)
                continue
            vals = np.asarray(sim.computes[c[0]].local(sim), dtype=np.float64)
            vals = vals if c[1] is None else vals[:, c[1] - 1]
            if n is not None and len(vals) != n:
                raise MdgpuError("Dump local count is not consistent across input fields")
            n = len(vals)
            cols.append(vals)
        cols = [np.arange(1, n + 1) if c is None else c for c in cols]
        box = state.box
        frame = io.StringIO()
        frame.write(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ENTRIES\n{n}\n")
        frame.write(f"ITEM: BOX BOUNDS {box.boundary_string}\n")
        for d in range(3):
            frame.write(f"{box.lo[d]:-1.16e} {box.hi[d]:-1.16e}\n")
        frame.write("ITEM: ENTRIES " + " ".join(self.fields) + "\n")
        fmt = " ".join("%d" if c is None else "%g" for c in self.columns) + " "  # LAMMPS ends lines with a space
        if n:
            table = np.empty((n, len(cols)), dtype=object)
            for k, col in enumerate(cols):
                table[:, k] = col
            np.savetxt(frame, table, fmt=fmt)
        self._emit(frame.getvalue().encode())
