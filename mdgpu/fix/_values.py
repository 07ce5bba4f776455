"""Global inputs of the averaging fixes (ave/time, vector, ave/histo): ``c_ID``, ``c_ID[i]``,
``f_ID``, ``f_ID[i]``, ``v_name``, ``v_name[i]``, parsed and checked with LAMMPS's messages.

A value reads a compute through its once-per-step cache (``Compute.scalar/vector``), a fix
through its ``compute_scalar/compute_vector/compute_array`` (LAMMPS's 0-based indices), and a
variable through ``sim.variables`` (the front end's Variables; the engine never imports it).
Variables may name thermo keywords, which read the host state: :func:`sync_for` copies it
from the backend first (sampling steps only).
"""
from __future__ import annotations

import re

import numpy as np

from ..compute.base import NOTHING, Demand
from ..errors import MdgpuError

VALUE_RE = re.compile(r"^([cfv])_([A-Za-z0-9_]+)(?:\[([^\]]*)\])?$")
KIND_NAME = {"c": "Compute", "f": "Fix", "v": "Variable"}


def is_value(word: str) -> bool:
    return word[:2] in ("c_", "f_", "v_")


def find_fix(sim, fid):
    for f in sim.fixes:
        if f.id == fid:
            return f
    return None


class Value:
    """One input: kind 'c' | 'f' | 'v', id, index (1-based; 0 = none), the word as given."""

    def __init__(self, word: str, style: str):
        m = VALUE_RE.match(word)
        if not m:
            raise MdgpuError(f"Invalid fix {style} argument: {word}")
        self.kind, self.id, idx = m.group(1), m.group(2), m.group(3)
        self.word = word
        if idx is None:
            self.index = 0
        elif "*" in idx:
            # expand_words leaves a wildcard it could not expand: LAMMPS then refuses the word
            raise MdgpuError(f"Invalid fix {style} argument: {word}")
        else:
            try:
                self.index = int(idx)
            except ValueError:
                raise MdgpuError(f"Illegal fix {style} command: invalid value {word}") from None
            if self.index <= 0:
                raise MdgpuError(f"Illegal fix {style} command: index of {word} must be positive")

    # --- checks at the fix command (LAMMPS's constructor) ------------------------------
    def check(self, sim, style, nevery, mode="scalar"):
        """LAMMPS's refusals for this input in fix ``style`` (``mode``: scalar or vector)."""
        what = "an array" if mode == "vector" and self.index else "a vector" if (self.index or mode == "vector") \
            else "a scalar"
        if self.kind == "c":
            comp = sim.computes.get(self.id)
            if comp is None:
                raise MdgpuError(f"Compute ID {self.id} for fix {style} does not exist")
            flag = {"a scalar": comp.scalar_flag, "a vector": comp.vector_flag,
                    "an array": getattr(comp, "array_flag", False)}[what]
            if not flag:
                raise MdgpuError(f"Fix {style} compute {self.id} does not calculate {what}")
            if mode == "scalar" and self.index and comp.size_vector and self.index > comp.size_vector:
                raise MdgpuError(f"Fix {style} compute {self.id} vector is accessed out-of-range")
        elif self.kind == "f":
            fix = find_fix(sim, self.id)
            if fix is None:
                raise MdgpuError(f"Fix ID {self.id} for fix {style} does not exist")
            flag = {"a scalar": getattr(fix, "scalar_flag", False), "a vector": getattr(fix, "vector_flag", False),
                    "an array": getattr(fix, "array_flag", False)}[what]
            if not flag:
                raise MdgpuError(f"Fix {style} fix {self.id} does not calculate {what}")
            if mode == "scalar" and self.index and self.index > fix.size_vector:
                raise MdgpuError(f"Fix {style} fix {self.id} vector is accessed out-of-range")
            if nevery % (getattr(fix, "global_freq", 1) or 1):
                raise MdgpuError(f"Fix {self.id} for fix {style} not computed at compatible time")
        else:
            vs = sim.variables
            if vs is None or not vs.exists(self.id):
                raise MdgpuError(f"Variable name {self.id} for fix {style} does not exist")
            if mode == "scalar" and not self.index and not vs.is_equal_style(self.id):
                raise MdgpuError(f"Fix {style} variable {self.id} is not equal-style variable")
            if (self.index or mode == "vector") and vs.style(self.id) != "vector":
                raise MdgpuError(f"Fix {style} variable {self.id} is not vector-style variable")
            if mode == "vector" and self.index:
                raise MdgpuError(f"Fix {style} mode vector variable {self.id} cannot be indexed")

    def extensive(self, sim) -> bool:
        """Whether the value is extensive (thermo divides it by the atom count with norm)."""
        if self.kind == "c":
            comp = sim.computes[self.id]
            return bool(comp.extvector if self.index else comp.extscalar)
        if self.kind == "f":
            fix = find_fix(sim, self.id)
            if not self.index:
                return bool(getattr(fix, "extscalar", False))
            ext = getattr(fix, "extvector", False)
            if isinstance(ext, (list, tuple)):
                return bool(ext[self.index - 1])
            if ext == -1:
                return bool(fix.extlist[self.index - 1])
            return bool(ext)
        return False

    def demand(self, sim) -> Demand:
        """What the step's force evaluation must produce for this value: a compute's demand;
        a variable may name pe or press, so energy and virial."""
        if self.kind == "c":
            comp = sim.computes.get(self.id)
            return comp.demand if comp is not None else NOTHING
        if self.kind == "v":
            return Demand(energy=True, virial=True)
        return NOTHING

    # --- evaluation on a sampling step ---------------------------------------------------
    def _source(self, sim, style):
        if self.kind == "c":
            comp = sim.computes.get(self.id)
            if comp is None:
                raise MdgpuError(f"Compute ID {self.id} for fix {style} does not exist")
            return comp
        if self.kind == "f":
            fix = find_fix(sim, self.id)
            if fix is None:
                raise MdgpuError(f"Fix ID {self.id} for fix {style} does not exist")
            return fix
        if sim.variables is None or not sim.variables.exists(self.id):
            raise MdgpuError(f"Variable name {self.id} for fix {style} does not exist")
        return sim.variables

    def scalar(self, sim, style) -> float:
        src = self._source(sim, style)
        if self.kind == "c":
            if not self.index:
                return float(src.scalar(sim))
            vec = src.vector(sim)
            return float(vec[self.index - 1]) if self.index <= len(vec) else 0.0
        if self.kind == "f":
            return float(src.compute_vector(self.index - 1) if self.index else src.compute_scalar())
        if self.index:
            vec = src.vector(self.id)
            return float(vec[self.index - 1]) if self.index <= len(vec) else 0.0
        return float(src.equal(self.id))

    def column(self, sim, style, nrows=None) -> np.ndarray:
        """The global vector (no index) or array column (index) this value names."""
        src = self._source(sim, style)
        if self.kind == "c":
            if self.index:
                return np.asarray(src.array(sim), dtype=float)[:, self.index - 1]
            return np.asarray(src.vector(sim), dtype=float)
        if self.kind == "f":
            n = nrows if nrows is not None else (src.size_array_rows if self.index else src.size_vector)
            if self.index:
                return np.array([src.compute_array(i, self.index - 1) for i in range(n)], dtype=float)
            return np.array([src.compute_vector(i) for i in range(n)], dtype=float)
        return np.asarray(src.vector(self.id), dtype=float)

    def length(self, sim) -> int:
        """Rows of the vector or array column (vector mode)."""
        if self.kind == "c":
            comp = sim.computes[self.id]
            if self.index and hasattr(comp, "lock_length"):  # per-chunk rows (LAMMPS's lock_length)
                return int(comp.lock_length(sim))
            return int(getattr(comp, "size_array_rows", 0) if self.index else comp.size_vector)
        if self.kind == "f":
            fix = find_fix(sim, self.id)
            return int(fix.size_array_rows if self.index else fix.size_vector)
        return len(sim.variables.vector(self.id))


WILD_RE = re.compile(r"^([cfv])_([A-Za-z0-9_]+)\[(\d*)\*(\d*)\]$")
MAXSMALLINT = 0x7FFFFFFF


def index_bounds(spec, nmax):
    """LAMMPS's utils::bounds for ``n``, ``*``, ``n*``, ``*m``, ``n*m`` over 1..nmax (1-based,
    inclusive), with its messages."""
    if spec.strip("*-0123456789"):
        raise MdgpuError(f"Invalid range string: {spec}")
    lo, star, hi = spec.partition("*")
    if not star:
        nlo = nhi = int(lo)
    else:
        nlo = int(lo) if lo else 1
        nhi = int(hi) if hi else nmax
    if nlo <= 0 or nhi <= 0:
        raise MdgpuError(f"Invalid range string: {spec}")
    if nhi > nmax:
        raise MdgpuError(f"Numeric index {nhi} is out of bounds (1-{nmax})")
    if nlo > nhi:
        raise MdgpuError(f"Numeric index {nlo} is out of bounds (1-{nhi})")
    return nlo, nhi


def _wild_columns(sim, kind, rid, mode):
    """How many entries ``[*]`` spans (LAMMPS's expand_args): mode 0 = a global vector's
    length, mode 1 = a global array's columns; else per-atom columns; None = not expanded."""
    if kind == "c":
        obj = sim.computes.get(rid)
    else:
        obj = find_fix(sim, rid)
    if obj is None:
        return None
    if mode == 0 and getattr(obj, "vector_flag", False):
        return int(obj.size_vector)
    if mode == 1 and getattr(obj, "array_flag", False):
        return int(obj.size_array_cols)
    if getattr(obj, "peratom_flag", False) and getattr(obj, "size_peratom_cols", 0):
        return int(obj.size_peratom_cols)
    return None


def expand_words(args, start, stop, sim, mode):
    """LAMMPS's utils::expand_args over ``args[start:stop]``: each ``c_ID[n*m]`` / ``f_ID[n*m]``
    becomes one word per entry (mode 0: of a global vector; 1: of a global array's or a
    per-atom array's columns), ``v_name[n*m]`` of a vector-style variable one per element (mode
    0, upper bound required). Words it cannot expand stay as they are (the caller refuses them)."""
    out = list(args[:start])
    for w in args[start:stop]:
        m = WILD_RE.match(w)
        if m is None:
            out.append(w)
            continue
        kind, rid, spec = m.group(1), m.group(2), f"{m.group(3)}*{m.group(4)}"
        if kind == "v":
            vs = sim.variables
            if mode != 0 or vs is None or not vs.exists(rid) or vs.style(rid) != "vector":
                out.append(w)
                continue
            _, nmax = index_bounds(spec, MAXSMALLINT)
            if nmax >= MAXSMALLINT:
                raise MdgpuError(f"Upper bound required to expand vector style variable {rid}")
        else:
            nmax = _wild_columns(sim, kind, rid, mode)
            if nmax is None:
                out.append(w)
                continue
        lo, hi = index_bounds(spec, nmax)
        out += [f"{kind}_{rid}[{i}]" for i in range(lo, hi + 1)]
    return out + list(args[stop:])


def prescan_mode(args, start):
    """expand_args's mode for the averaging fixes with a ``mode`` keyword: 1 for vector."""
    for a, b in zip(args[start:], args[start + 1:]):
        if a == "mode" and b == "vector":
            return 1
    return 0


def value_span(args, start, also=()):
    """End of the run of c_/f_/v_ words (and words in ``also``) from ``start``."""
    k = start
    while k < len(args) and (is_value(args[k]) or args[k] in also):
        k += 1
    return k


def parse_values(args, start, style):
    """(values, index of the first word after them): the c_/f_/v_ words from ``start``."""
    values = []
    k = start
    while k < len(args) and is_value(args[k]):
        values.append(Value(args[k], style))
        k += 1
    return values, k


def sync_for(sim, values) -> None:
    """Thermo keywords in variables and the per-atom computes read the host state: copy it
    from the backend (a no-op on host backends; a device-to-host copy on cuda, on sampling
    steps only). Computes with ``reads_host_state = False`` reduce on the backend (or copy
    what they need themselves), so sampling only them copies nothing; those that also read
    the host box (``reads_host_box``: pe's tail term, pressure's volume) copy it when the
    device moves the box (a barostat, shrink-wrapping), as the host box is updated by the copy."""
    be = sim.backend
    box_moves = getattr(be, "box_change", False) or getattr(be, "shrink", False)
    for v in values:
        comp = sim.computes.get(v.id) if v.kind == "c" else None
        if v.kind == "v" or (comp is not None and (getattr(comp, "reads_host_state", True)
                                                   or (box_moves and getattr(comp, "reads_host_box", False)))):
            be.sync_to_host(sim.state)
            return


def next_valid(step, nevery, nrepeat, nfreq, start=0):
    """LAMMPS's nextvalid() of the Nevery/Nrepeat/Nfreq averaging fixes: the first sampling
    step of the next Nfreq window at or after ``step`` (and not before ``start``)."""
    nvalid = (step // nfreq) * nfreq + nfreq
    while nvalid < start:
        nvalid += nfreq
    if nvalid - nfreq == step and nrepeat == 1:
        nvalid = step
    else:
        nvalid -= (nrepeat - 1) * nevery
    if nvalid < step:
        nvalid += nfreq
    return nvalid
