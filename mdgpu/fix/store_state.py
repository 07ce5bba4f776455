"""``fix ID GROUP store/state N input1 input2 ... [com yes|no]``: LAMMPS's snapshot of per-atom
values. Inputs are atom attributes (id type mass x y z xs ys zs xu yu zu xsu ysu zsu ix iy iz
vx vy vz fx fy fz), per-atom computes (c_ID, c_ID[i], c_ID[*]), per-atom fixes (f_ID, f_ID[i])
and atom-style variables (v_name, through ``sim.variables``). The attributes are stored when
the fix is defined, the c_/f_/v_ values at the set-up of the first run, and everything again
every N steps (N = 0: never again). ``com yes``: xu yu zu relative to the group's centre of
mass. Atoms outside the group store 0. A per-atom vector (one input) or array, read by dump
custom, compute reduce and variables as f_ID / f_ID[i].

Values are kept by atom id (LAMMPS carries them with the atoms), so the backend's sorts do
not disturb them; they are read from the host copy of the state (a device backend copies it
on the storing steps only).
"""
from __future__ import annotations

import numpy as np

from ..compute._peratom import lookup_by_id
from ..compute._peratom_refs import (atom_variable, check_column, check_refs_exist, id_table,
                                     peratom_source, peratom_values, refs_demand)
from ..compute.base import NOTHING
from ..errors import MdgpuError
from ..parse import integer
from ..styles import fix_style
from ._values import VALUE_RE
from .base import Fix

ATTRIBUTES = ("id", "type", "mass", "x", "y", "z", "xs", "ys", "zs", "xu", "yu", "zu", "xsu", "ysu",
              "zsu", "ix", "iy", "iz", "vx", "vy", "vz", "fx", "fy", "fz")
# LAMMPS's inputs that atom_style atomic does not allocate
UNALLOCATED = ("mol", "proc", "q", "mux", "muy", "muz", "mu", "radius", "diameter", "omegax", "omegay",
               "omegaz", "angmomx", "angmomy", "angmomz", "tqx", "tqy", "tqz", "heatflow", "temperature")


def attribute(sim, st, word, cm):
    """One atom attribute for every atom (storage order); ``cm``: centre of mass for com yes."""
    box = st.box
    d = "xyz".index(word[0]) if word[0] in "xyz" else None
    if word == "id":
        return st.ids.astype(np.float64)
    if word == "type":
        return st.types.astype(np.float64)
    if word == "mass":
        return np.asarray(st.per_atom_mass(), dtype=np.float64)
    if word in ("x", "y", "z"):
        return st.x[:, d].astype(np.float64)
    if word in ("ix", "iy", "iz"):
        return st.image[:, "xyz".index(word[1])].astype(np.float64)
    if word[0] in "vf":
        return getattr(st, word[0])[:, "xyz".index(word[1])].astype(np.float64)
    if word in ("xu", "yu", "zu"):
        vals = st.unwrapped()[:, d]
        return vals - cm[d] if cm is not None else vals
    lam = box.x2lamda(st.x)[:, d] if box.triclinic else (st.x[:, d] - box.lo[d]) / box.lengths[d]
    if word in ("xsu", "ysu", "zsu"):
        lam = lam + st.image[:, d]
    return np.asarray(lam, dtype=np.float64)


@fix_style("store/state")
class FixStoreState(Fix):
    style = "store/state"
    peratom_flag = True
    peratom_freq = 1

    def __init__(self, fix_id, group, bit, nevery, inputs, com):
        super().__init__(fix_id, group, bit)
        self.store_every, self.inputs, self.com = nevery, inputs, com
        # N = 0: the run loop's end_of_step never comes (no compiled segment is cut for it)
        self.nevery = nevery if nevery > 0 else 2 ** 62
        self.size_peratom_cols = 0 if len(inputs) == 1 else len(inputs)
        self.first = True
        self.table = None  # stored values by atom id (ids x inputs)

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        if len(args) < 2:
            raise MdgpuError("Illegal fix store/state command: missing argument(s)")
        nevery = integer(args[0])
        if nevery < 0:
            raise MdgpuError(f"Invalid fix store/state never value {nevery}")
        inputs, k = [], 1
        while k < len(args):
            w = args[k]
            if w in UNALLOCATED:
                raise MdgpuError(f"Fix store/state for atom property {w} that isn't allocated")
            if w in ATTRIBUTES:
                inputs.append((w, None, None, 0))
            else:
                m = VALUE_RE.match(w)
                if not m:
                    break
                spec = m.group(3)
                if spec is not None and spec != "*" and not spec.isdigit():
                    raise MdgpuError(f"Illegal fix store/state command: {w}")
                inputs.append((w, m.group(1), m.group(2), spec if spec == "*" else int(spec or 0)))
            k += 1
        com = False
        while k < len(args):
            if args[k] != "com":
                raise MdgpuError(f"Unknown fix store/state keyword: {args[k]}")
            if k + 2 > len(args):
                raise MdgpuError("Illegal fix store/state com command: missing argument")
            if args[k + 1] not in ("yes", "no"):
                raise MdgpuError(f"Expected boolean parameter instead of '{args[k + 1]}' in input script or data file")
            com = args[k + 1] == "yes"
            k += 2
        if not inputs:
            raise MdgpuError("Illegal fix store/state command: no values")
        return cls(fix_id, group, bit, nevery, inputs, com)

    # --- definition: LAMMPS's constructor checks, then the attributes stored now ----------
    def at_definition(self, sim, lattice_scale=None):
        expanded = []
        for word, kind, rid, idx in self.inputs:
            if kind in ("c", "f"):
                src, cols, what = peratom_source(sim, kind, rid, "fix store/state")
                if kind == "f" and self.store_every % (getattr(src, "peratom_freq", 1) or 1):
                    raise MdgpuError(f"Fix {rid} for fix store/state not computed at compatible time")
            elif kind == "v":
                atom_variable(sim, rid, "fix store/state")
                if idx:
                    raise MdgpuError(f"Illegal fix store/state command: {word}")
                expanded.append((word, kind, rid, 0))
                continue
            else:
                expanded.append((word, kind, rid, idx))
                continue
            if idx == "*":
                if not cols:
                    raise MdgpuError(f"{what} does not calculate a per-atom array")
                expanded += [(f"{kind}_{rid}[{i}]", kind, rid, i) for i in range(1, cols + 1)]
                continue
            check_column(what, idx, cols, article="")
            expanded.append((word, kind, rid, idx))
        self.inputs = expanded
        self.size_peratom_cols = 0 if len(expanded) == 1 else len(expanded)
        self.table = id_table(sim.state, len(expanded))
        self._store(sim, attributes=True, references=False)

    # --- the run --------------------------------------------------------------------------
    def _has_references(self):
        return any(kind is not None for _, kind, _, _ in self.inputs)

    def demand_at(self, sim, step):
        """The force evaluation's extra products where c_/v_ values are stored."""
        due = self.first or (self.store_every and step % self.store_every == 0)
        if not due or not self._has_references():
            return NOTHING
        return refs_demand(sim, ((kind, rid) for _, kind, rid, _ in self.inputs))

    def setup(self, sim):
        check_refs_exist(sim, ((kind, rid) for _, kind, rid, _ in self.inputs), "fix store/state")
        if self.first:
            self._store(sim, attributes=False, references=True)
            self.first = False

    def end_of_step(self, sim):
        if self.store_every:
            self._store(sim, attributes=True, references=True)

    def _store(self, sim, attributes, references):
        st = sim.state
        sim.backend.sync_to_host(st)
        self.table = id_table(st, len(self.inputs), self.table)
        sel = st.in_group(self.bit)
        cm = self._com(sim, st, sel) if self.com else None
        for j, (word, kind, rid, idx) in enumerate(self.inputs):
            if kind is None and not attributes or kind is not None and not references:
                continue
            vals = attribute(sim, st, word, cm) if kind is None else peratom_values(sim, kind, rid, idx)
            col = np.zeros(len(self.table))
            col[st.ids[sel]] = vals[sel]
            self.table[:, j] = col

    @staticmethod
    def _com(sim, st, sel):
        """The group's centre of mass from unwrapped positions (LAMMPS's group xcm)."""
        m = st.per_atom_mass()[sel]
        total = float(m.sum())
        if total <= 0.0:
            return np.zeros(3)
        return (m[:, None] * st.unwrapped()[sel]).sum(axis=0) / total

    def peratom(self, sim):
        """The stored values in storage order: N (one input) or N x inputs."""
        out = lookup_by_id(sim.state, self.table)
        return out[:, 0] if self.size_peratom_cols == 0 else out

    compute_peratom = peratom
