"""``fix ID GROUP ave/correlate Nevery Nrepeat Nfreq values... [type T] [ave one|running]
[start S] [prefactor P] [file F] [overwrite] [title1..3]``: LAMMPS's time correlations
C_ij(k Nevery) = < V_i(t - k Nevery) V_j(t) > of global scalars sampled every Nevery steps,
lags 0..Nrepeat-1, written on multiples of Nfreq (LAMMPS's file layout) and held as a global
array Nrepeat x (TimeDelta, Ncount, C...). ``type``: auto | upper | lower | auto/upper |
auto/lower | full (the pairs LAMMPS forms).
"""
from __future__ import annotations

import numpy as np

from ..compute.base import NOTHING
from ..errors import MdgpuError
from ..styles import fix_style
from ._sampling import (OutputFile, c_format, check_window, lammps_float, lammps_int, values_demand,
                        window_numbers)
from ._values import expand_words, parse_values, sync_for, value_span
from .base import Fix

TYPES = ("auto", "upper", "lower", "auto/upper", "auto/lower", "full")


def pairs(kind, n):
    """(i, j) of each correlation, in LAMMPS's column order."""
    if kind == "auto":
        return [(i, i) for i in range(n)]
    if kind == "upper":
        return [(i, j) for i in range(n) for j in range(i + 1, n)]
    if kind == "lower":
        return [(i, j) for i in range(n) for j in range(i)]
    if kind == "auto/upper":
        return [(i, j) for i in range(n) for j in range(i, n)]
    if kind == "auto/lower":
        return [(i, j) for i in range(n) for j in range(i + 1)]
    return [(i, j) for i in range(n) for j in range(n)]


@fix_style("ave/correlate")
class FixAveCorrelate(OutputFile, Fix):
    style = "ave/correlate"
    array_flag = True
    extarray = False

    def __init__(self, fix_id, group, bit, nevery, nrepeat, nfreq, values, opts, titles):
        super().__init__(fix_id, group, bit)
        self.nevery, self.nrepeat, self.nfreq, self.values = nevery, nrepeat, nfreq, values
        self.type, self.ave, self.startstep = opts["type"], opts["ave"], opts["start"]
        self.prefactor, self.file, self.overwrite = opts["prefactor"], opts["file"], opts["overwrite"]
        self.titles = titles
        self.global_freq = nfreq
        self.pairs = pairs(self.type, len(values))
        self.size_array_rows, self.size_array_cols = nrepeat, len(self.pairs) + 2
        self.ring = np.zeros((nrepeat, len(values)))
        self.count = np.zeros(nrepeat, dtype=np.int64)
        self.corr = np.zeros((nrepeat, len(self.pairs)))
        self.save_count = np.zeros(nrepeat, dtype=np.int64)
        self.save_corr = np.zeros((nrepeat, len(self.pairs)))
        self.last, self.nsample = -1, 0
        self.fp = None

    @classmethod
    def expand_args(cls, args, sim):
        """c_ID[*] / f_ID[n*m] / v_name[*m] value words expanded as LAMMPS's constructor does."""
        start = 3
        return expand_words(args, start, value_span(args, start), sim, 0)

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        nevery, nrepeat, nfreq = window_numbers("ave/correlate", args)
        values, k = parse_values(args, 3, "ave/correlate")
        opts = dict(type="auto", ave="one", start=0, prefactor=1.0, file=None, overwrite=False)
        titles = [None, None, None]
        while k < len(args):
            key = args[k]
            if key == "overwrite":
                opts["overwrite"] = True
                k += 1
                continue
            if key not in ("type", "ave", "start", "prefactor", "file", "title1", "title2", "title3"):
                raise MdgpuError(f"Unkown fix ave/correlate keyword: {key}")  # LAMMPS's spelling
            if k + 1 >= len(args):
                raise MdgpuError(f"Illegal fix ave/correlate {key} command: missing argument(s)")
            arg = args[k + 1]
            if key == "type":
                if arg not in TYPES:
                    raise MdgpuError(f"Unknown fix ave/correlate type: {arg}")
                opts["type"] = arg
            elif key == "ave":
                if arg not in ("one", "running"):
                    raise MdgpuError(f"Unknown fix ave/correlate ave mode: {arg}")
                opts["ave"] = arg
            elif key == "start":
                opts["start"] = lammps_int(arg)
            elif key == "prefactor":
                opts["prefactor"] = lammps_float(arg)
            elif key == "file":
                opts["file"] = arg
            else:
                titles[int(key[-1]) - 1] = arg
            k += 2
        if not values:
            raise MdgpuError("No values from computes, fixes, or variables used in fix ave/correlate command")
        check_window("ave/correlate", nevery, nrepeat, nfreq)
        if opts["overwrite"] and opts["ave"] != "running":
            raise MdgpuError("Fix ave/correlate overwrite keyword requires ave running setting")
        return cls(fix_id, group, bit, nevery, nrepeat, nfreq, values, opts, tuple(titles))

    def at_definition(self, sim, lattice_scale=None):
        for v in self.values:
            v.check(sim, "ave/correlate", self.nevery)
        self.nvalid = self._next_valid(sim.step)
        if self.file is None:
            return
        # LAMMPS's header names fewer pairs than it computes for lower (j < i-1) and
        # auto/lower (j < i); the columns are all there. Written as LAMMPS writes it.
        n = len(self.values)
        named = {"lower": [(i, j) for i in range(n) for j in range(i - 1)],
                 "auto/lower": pairs("lower", n)}.get(self.type, self.pairs)
        names = "".join(f" {self.values[i].word}*{self.values[j].word}" for i, j in named)
        self._open_output("ave/correlate", self.file, False, self.titles,
                          [f"# Time-correlated data for fix {self.id}", "# Timestep Number-of-time-windows",
                           "# Index TimeDelta Ncount" + names])

    def _next_valid(self, step):
        """This step if a multiple of Nevery, else the next one; not before ``start``."""
        nvalid = max(step, self.startstep)
        if nvalid % self.nevery:
            nvalid = (nvalid // self.nevery) * self.nevery + self.nevery
        return nvalid

    def setup(self, sim):
        if self.nvalid < sim.step:
            self.last, self.nsample = -1, 0
            self.nvalid = self._next_valid(sim.step)
        self.end_of_step(sim)

    def demand_at(self, sim, step):
        return values_demand(sim, self.values) if step == self.nvalid else NOTHING

    def _accumulate(self):
        """Correlations the latest sample completes: lag k pairs V_i k samples ago with V_j now."""
        n = self.nsample
        self.count[:n] += 1
        now = self.ring[self.last]
        for k in range(n):
            then = self.ring[(self.last - k) % self.nrepeat]
            for p, (i, j) in enumerate(self.pairs):
                self.corr[k, p] += then[i] * now[j]

    def end_of_step(self, sim):
        step = sim.step
        if step != self.nvalid:
            return
        sync_for(sim, self.values)
        self.last = (self.last + 1) % self.nrepeat
        self.ring[self.last] = [v.scalar(sim, "ave/correlate") for v in self.values]
        self.nsample = min(self.nsample + 1, self.nrepeat)
        self.nvalid += self.nevery
        self._accumulate()
        if step % self.nfreq:
            return
        self.save_count = self.count.copy()
        with np.errstate(invalid="ignore", divide="ignore"):
            self.save_corr = np.where(self.count[:, None] > 0,
                                      self.prefactor * self.corr / np.maximum(self.count, 1)[:, None], 0.0)
        if self.fp is not None:
            self._write(step)
        if self.ave == "one":
            self.count[:] = 0
            self.corr[:] = 0.0
            self.nsample = 1
            self._accumulate()

    def _write(self, step):
        fp = self.fp
        self._rewind()
        lines = [f"{step} {self.nrepeat}"]
        for k in range(self.nrepeat):
            c = int(self.count[k])
            if c:
                vals = "".join(c_format(" %g", self.prefactor * x / c) for x in self.corr[k])
            else:
                vals = " 0.0" * len(self.pairs)
            lines.append(f"{k + 1} {k * self.nevery} {c}{vals}")
        fp.write("\n".join(lines) + "\n")
        fp.flush()

    def compute_array(self, i, j, sim=None):
        if j == 0:
            return float(i * self.nevery)
        if j == 1:
            return float(self.save_count[i])
        return float(self.save_corr[i, j - 2]) if self.save_count[i] else 0.0
