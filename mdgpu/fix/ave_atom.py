"""``fix ID GROUP ave/atom Nevery Nrepeat Nfreq values...``: LAMMPS's per-atom time average of
atom attributes (x y z vx vy vz fx fy fz), per-atom computes (c_ID, c_ID[i]) and
per-atom fixes (f_ID, f_ID[i]) over Nrepeat samples Nevery apart ending on each multiple of
Nfreq; a per-atom vector (one value) or array (one column per value), 0 for atoms outside
the group, readable by dump custom f_ID / f_ID[i] on multiples of Nfreq.

The sums are kept by atom id (LAMMPS carries them with the atoms), so the backend's sorts
do not disturb them. Sampling reads the host state: on a device backend the state is copied
to the host on sampling steps only.
"""
from __future__ import annotations

import numpy as np

from ..compute._peratom import lookup_by_id
from ..compute.base import NOTHING
from ..errors import MdgpuError, NotSupportedError
from ..styles import fix_style
from ._values import VALUE_RE, find_fix, next_valid
from .ave_time import lammps_int
from .base import Fix

ATTRIBUTES = {"x": ("x", 0), "y": ("x", 1), "z": ("x", 2), "vx": ("v", 0), "vy": ("v", 1),
              "vz": ("v", 2), "fx": ("f", 0), "fy": ("f", 1), "fz": ("f", 2)}


@fix_style("ave/atom")
class FixAveAtom(Fix):
    style = "ave/atom"
    peratom_flag = True

    def __init__(self, fix_id, group, bit, nevery, nrepeat, nfreq, words):
        super().__init__(fix_id, group, bit)
        self.nevery, self.nrepeat, self.nfreq, self.words = nevery, nrepeat, nfreq, words
        self.size_peratom_cols = 0 if len(words) == 1 else len(words)
        self.peratom_freq = nfreq
        self.irepeat = 0
        self.table = None   # sums / averages by atom id (ids x values)

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        if len(args) < 4:
            raise MdgpuError("Illegal fix ave/atom command: missing argument(s)")
        nevery, nrepeat, nfreq = (lammps_int(w) for w in args[:3])
        words = []
        for w in args[3:]:
            if w not in ATTRIBUTES:
                m = VALUE_RE.match(w)
                if not m:
                    raise MdgpuError(f"Invalid fix ave/atom argument: {w}")
                if "*" in (m.group(3) or ""):
                    raise NotSupportedError(f"wildcard {w} in fix ave/atom is not supported by mdgpu")
            words.append(w)
        if nevery <= 0:
            raise MdgpuError(f"Illegal fix ave/atom nevery value: {nevery}")
        if nrepeat <= 0:
            raise MdgpuError(f"Illegal fix ave/atom nrepeat value: {nrepeat}")
        if nfreq <= 0:
            raise MdgpuError(f"Illegal fix ave/atom nfreq value: {nfreq}")
        if nfreq % nevery or nrepeat * nevery > nfreq:
            raise MdgpuError("Inconsistent fix ave/atom nevery/nrepeat/nfreq values")
        return cls(fix_id, group, bit, nevery, nrepeat, nfreq, words)

    def _refs(self):
        for w in self.words:
            if w in ATTRIBUTES:
                yield w, None, None, 0
            else:
                m = VALUE_RE.match(w)
                yield w, m.group(1), m.group(2), int(m.group(3)) if m.group(3) else 0

    def at_definition(self, sim, lattice_scale=None):
        for _, kind, rid, idx in self._refs():
            if kind == "c":
                comp = sim.computes.get(rid)
                if comp is None:
                    raise MdgpuError(f"Compute ID {rid} for fix ave/atom does not exist")
                if not comp.peratom_flag:
                    raise MdgpuError(f"Fix ave/atom compute {rid} does not calculate per-atom values")
                if idx == 0 and comp.size_peratom_cols:
                    raise MdgpuError(f"Fix ave/atom compute {rid} does not calculate a per-atom vector")
                if idx and not comp.size_peratom_cols:
                    raise MdgpuError(f"Fix ave/atom compute {rid} does not calculate a per-atom array")
                if idx > comp.size_peratom_cols:
                    raise MdgpuError(f"Fix ave/atom compute {rid} array is accessed out-of-range")
            elif kind == "f":
                fix = find_fix(sim, rid)
                if fix is None:
                    raise MdgpuError(f"Fix ID {rid} for fix ave/atom does not exist")
                if not getattr(fix, "peratom_flag", False):
                    raise MdgpuError(f"Fix ave/atom fix {rid} does not calculate per-atom values")
                cols = getattr(fix, "size_peratom_cols", 0)
                if idx == 0 and cols:
                    raise MdgpuError(f"Fix ave/atom fix {rid} does not calculate a per-atom vector")
                if idx and not cols:
                    raise MdgpuError(f"Fix ave/atom fix {rid} does not calculate a per-atom array")
                if idx > cols:
                    raise MdgpuError(f"Fix ave/atom fix {rid} array is accessed out-of-range")
                if self.nevery % getattr(fix, "peratom_freq", 1):
                    raise MdgpuError(f"Fix {rid} for fix ave/atom not computed at compatible time")
            elif kind == "v":
                vs = sim.variables
                if vs is None or not vs.exists(rid):
                    raise MdgpuError(f"Variable name {rid} for fix ave/atom does not exist")
                if not vs.is_atom_style(rid):
                    raise MdgpuError(f"Fix ave/atom variable {rid} is not atom-style variable")
        st = sim.state
        self.table = np.zeros((int(st.ids.max()) + 1 if st.natoms else 1, len(self.words)))
        self.nvalid = self._next_valid(sim.step)

    def _next_valid(self, step):
        return next_valid(step, self.nevery, self.nrepeat, self.nfreq)

    def setup(self, sim):
        if self.nvalid < sim.step:
            self.irepeat = 0
            self.nvalid = self._next_valid(sim.step)
        self.end_of_step(sim)

    def demand_at(self, sim, step):
        if step != self.nvalid:
            return NOTHING
        d = NOTHING
        for _, kind, rid, _ in self._refs():
            if kind == "c" and rid in sim.computes:
                d = d | sim.computes[rid].demand
            elif kind == "v" and sim.variables is not None:
                d = d | sim.variables.demand(rid)
        return d

    def _sample(self, sim, word, kind, rid, idx):
        st = sim.state
        if kind is None:
            arr, dim = ATTRIBUTES[word]
            return getattr(st, arr)[:, dim]
        if kind == "v":
            return np.asarray(sim.variables.evaluate_atom(rid), dtype=float)
        src = sim.computes[rid] if kind == "c" else find_fix(sim, rid)
        vals = np.asarray(src.peratom(sim), dtype=float)
        return vals[:, idx - 1] if idx else vals

    def end_of_step(self, sim):
        if sim.step != self.nvalid:
            return
        st = sim.state
        sim.backend.sync_to_host(st)
        sel = st.in_group(self.bit)
        if self.irepeat == 0:
            self.table[:] = 0.0
        need = int(st.ids.max()) + 1 if st.natoms else 1
        if need > len(self.table):
            self.table = np.vstack([self.table, np.zeros((need - len(self.table), len(self.words)))])
        ids = st.ids[sel]
        for j, (word, kind, rid, idx) in enumerate(self._refs()):
            self.table[ids, j] += self._sample(sim, word, kind, rid, idx)[sel]
        self.irepeat += 1
        if self.irepeat < self.nrepeat:
            self.nvalid += self.nevery
            return
        self.irepeat = 0
        self.nvalid = sim.step + self.nfreq - (self.nrepeat - 1) * self.nevery
        self.table /= self.nrepeat

    def peratom(self, sim):
        """The averages in storage order: N (one value) or N x values."""
        out = lookup_by_id(sim.state, self.table)
        return out[:, 0] if self.size_peratom_cols == 0 else out
