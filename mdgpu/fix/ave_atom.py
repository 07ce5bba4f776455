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

from ..compute._peratom import lookup_by_id
from ..compute._peratom_refs import (atom_variable, check_column, id_table, peratom_source,
                                     peratom_values, refs_demand)
from ..errors import MdgpuError
from ..styles import fix_style
from ._sampling import SamplingWindow, check_window, window_numbers
from ._values import VALUE_RE, expand_words
from .base import Fix

ATTRIBUTES = {"x": ("x", 0), "y": ("x", 1), "z": ("x", 2), "vx": ("v", 0), "vy": ("v", 1),
              "vz": ("v", 2), "fx": ("f", 0), "fy": ("f", 1), "fz": ("f", 2)}


@fix_style("ave/atom")
class FixAveAtom(SamplingWindow, Fix):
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
    def expand_args(cls, args, sim):
        """c_ID[*] / f_ID[n*m] / v_name[*m] value words expanded as LAMMPS's constructor does."""
        start = 3
        return expand_words(args, start, len(args), sim, 1)

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        nevery, nrepeat, nfreq = window_numbers("ave/atom", args)
        words = []
        for w in args[3:]:
            if w not in ATTRIBUTES:
                m = VALUE_RE.match(w)
                if not m:
                    raise MdgpuError(f"Invalid fix ave/atom argument: {w}")
                if "*" in (m.group(3) or ""):  # a wildcard expand_args could not expand
                    raise MdgpuError(f"Invalid fix ave/atom argument: {w}")
            words.append(w)
        check_window("ave/atom", nevery, nrepeat, nfreq)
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
            if kind in ("c", "f"):
                src, cols, prefix = peratom_source(sim, kind, rid, "fix ave/atom")
                check_column(prefix, idx, cols)
                if kind == "f" and self.nevery % getattr(src, "peratom_freq", 1):
                    raise MdgpuError(f"Fix {rid} for fix ave/atom not computed at compatible time")
            elif kind == "v":
                atom_variable(sim, rid, "fix ave/atom")
        self.table = id_table(sim.state, len(self.words))
        self.nvalid = self._next_valid(sim.step)

    def _sample_demand(self, sim):
        return refs_demand(sim, ((kind, rid) for _, kind, rid, _ in self._refs()))

    def _sample(self, sim, word, kind, rid, idx):
        if kind is None:
            arr, dim = ATTRIBUTES[word]
            return getattr(sim.state, arr)[:, dim]
        return peratom_values(sim, kind, rid, idx)

    def end_of_step(self, sim):
        if sim.step != self.nvalid:
            return
        st = sim.state
        sim.backend.sync_to_host(st)
        sel = st.in_group(self.bit)
        if self.irepeat == 0:
            self.table[:] = 0.0
        self.table = id_table(st, len(self.words), self.table)
        ids = st.ids[sel]
        for j, (word, kind, rid, idx) in enumerate(self._refs()):
            self.table[ids, j] += self._sample(sim, word, kind, rid, idx)[sel]
        if not self._window_done(sim.step):
            return
        self.table /= self.nrepeat

    def peratom(self, sim):
        """The averages in storage order: N (one value) or N x values."""
        out = lookup_by_id(sim.state, self.table)
        return out[:, 0] if self.size_peratom_cols == 0 else out
