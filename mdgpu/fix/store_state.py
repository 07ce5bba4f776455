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
from ..compute.base import NOTHING
from ..errors import MdgpuError
from ..parse import integer
from ..styles import fix_style
from ._values import VALUE_RE, find_fix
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
            if kind == "c":
                comp = sim.computes.get(rid)
                if comp is None:
                    raise MdgpuError(f"Compute ID {rid} for fix store/state does not exist")
                if not comp.peratom_flag:
                    raise MdgpuError(f"Fix store/state compute {rid} does not calculate per-atom values")
                cols = comp.size_peratom_cols
                what = f"Fix store/state compute {rid}"
            elif kind == "f":
                fix = find_fix(sim, rid)
                if fix is None:
                    raise MdgpuError(f"Fix ID {rid} for fix store/state does not exist")
                if not getattr(fix, "peratom_flag", False):
                    raise MdgpuError(f"Fix store/state fix {rid} does not calculate per-atom values")
                cols = getattr(fix, "size_peratom_cols", 0)
                what = f"Fix store/state fix {rid}"
                if self.store_every % (getattr(fix, "peratom_freq", 1) or 1):
                    raise MdgpuError(f"Fix {rid} for fix store/state not computed at compatible time")
            elif kind == "v":
                vs = sim.variables
                if vs is None or not vs.exists(rid):
                    raise MdgpuError(f"Variable name {rid} for fix store/state does not exist")
                if not vs.is_atom_style(rid):
                    raise MdgpuError(f"Fix store/state variable {rid} is not atom-style variable")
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
            if idx == 0 and cols:
                raise MdgpuError(f"{what} does not calculate per-atom vector")
            if idx and not cols:
                raise MdgpuError(f"{what} does not calculate per-atom array")
            if idx and idx > cols:
                raise MdgpuError(f"{what} array is accessed out-of-range")
            expanded.append((word, kind, rid, idx))
        self.inputs = expanded
        self.size_peratom_cols = 0 if len(expanded) == 1 else len(expanded)
        st = sim.state
        self.table = np.zeros((int(st.ids.max()) + 1 if st.natoms else 1, len(expanded)))
        self._store(sim, attributes=True, references=False)

    # --- the run --------------------------------------------------------------------------
    def _has_references(self):
        return any(kind is not None for _, kind, _, _ in self.inputs)

    def demand_at(self, sim, step):
        """The force evaluation's extra products where c_/v_ values are stored."""
        due = self.first or (self.store_every and step % self.store_every == 0)
        if not due or not self._has_references():
            return NOTHING
        d = NOTHING
        for _, kind, rid, _ in self.inputs:
            if kind == "c" and rid in sim.computes:
                d = d | sim.computes[rid].demand
            elif kind == "v" and sim.variables is not None:
                d = d | sim.variables.demand(rid)
        return d

    def setup(self, sim):
        for _, kind, rid, _ in self.inputs:  # LAMMPS's init: the references still exist
            if kind == "c" and rid not in sim.computes:
                raise MdgpuError(f"Compute ID {rid} for fix store/state does not exist")
            if kind == "f" and find_fix(sim, rid) is None:
                raise MdgpuError(f"Fix ID {rid} for fix store/state does not exist")
            if kind == "v" and (sim.variables is None or not sim.variables.exists(rid)):
                raise MdgpuError(f"Variable name {rid} for fix store/state does not exist")
        if self.first:
            self._store(sim, attributes=False, references=True)
            self.first = False

    def end_of_step(self, sim):
        if self.store_every:
            self._store(sim, attributes=True, references=True)

    def _store(self, sim, attributes, references):
        st = sim.state
        sim.backend.sync_to_host(st)
        need = int(st.ids.max()) + 1 if st.natoms else 1
        if need > len(self.table):
            self.table = np.vstack([self.table, np.zeros((need - len(self.table), len(self.inputs)))])
        sel = st.in_group(self.bit)
        cm = self._com(sim, st, sel) if self.com else None
        for j, (word, kind, rid, idx) in enumerate(self.inputs):
            if kind is None and not attributes or kind is not None and not references:
                continue
            if kind is None:
                vals = attribute(sim, st, word, cm)
            elif kind == "v":
                vals = np.asarray(sim.variables.evaluate_atom(rid), dtype=np.float64)
            else:
                src = sim.computes[rid] if kind == "c" else find_fix(sim, rid)
                vals = np.asarray(src.peratom(sim), dtype=np.float64)
                vals = vals[:, idx - 1] if idx else vals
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
