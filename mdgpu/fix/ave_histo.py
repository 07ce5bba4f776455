"""``fix ID GROUP ave/histo Nevery Nrepeat Nfreq lo hi Nbin values... [keywords]``: LAMMPS's
histogram of global scalars (mode scalar), or of global vectors and per-atom values (mode
vector: x y z vx vy vz fx fy fz, per-atom c_ID / f_ID, global-vector c_ID / f_ID, vector-style
v_name), counted over Nrepeat samples ending on each multiple of Nfreq and combined with
ave one | running | window M; written in LAMMPS's file layout. Global vector (total,
missing, min, max) and array (Nbin x (coord, count, count/total)).

Per-atom inputs read the host state: on a device backend it is copied on sampling steps.
"""
from __future__ import annotations

import numpy as np

from ..errors import MdgpuError
from ..styles import fix_style
from ._sampling import (OutputFile, SamplingWindow, ave_mode, c_format, check_window, lammps_float,
                        lammps_int, shortest, values_demand, window_numbers)
from ._values import VALUE_RE, expand_words, prescan_mode, sync_for, Value, value_span
from .ave_atom import ATTRIBUTES
from .base import Fix

BIG = 1.0e20
KEYWORDS = ("file", "append", "kind", "ave", "start", "mode", "beyond", "overwrite", "title1",
            "title2", "title3")


@fix_style("ave/histo")
class FixAveHisto(SamplingWindow, OutputFile, Fix):
    style = "ave/histo"
    vector_flag = True
    size_vector = 4
    array_flag = True
    size_array_cols = 3
    extvector = extarray = False

    def __init__(self, fix_id, group, bit, nevery, nrepeat, nfreq, lo, hi, nbins, words, opts, titles):
        super().__init__(fix_id, group, bit)
        self.nevery, self.nrepeat, self.nfreq = nevery, nrepeat, nfreq
        self.beyond = opts["beyond"]
        if self.beyond == "extra":
            nbins += 2  # LAMMPS adds a bin below lo and one above hi to the Nbin given
        self.lo, self.hi, self.nbins, self.words = lo, hi, nbins, words
        self.size_array_rows = nbins
        self.global_freq = nfreq
        self.mode, self.ave, self.nwindow = opts["mode"], opts["ave"], opts["nwindow"]
        self.startstep = opts["start"]
        self.file, self.append, self.overwrite = opts["file"], opts["append"], opts["overwrite"]
        self.titles = titles
        self.fp = None
        inner = nbins - 2 if self.beyond == "extra" else nbins
        self.binsize = (hi - lo) / inner
        self.bininv = 1.0 / self.binsize
        self.coord = lo + self.binsize * (np.arange(nbins) + 0.5)
        if self.beyond == "extra":
            self.coord = np.concatenate([[lo], lo + self.binsize * (np.arange(nbins - 2) + 0.5), [hi]])
        self.stats_total = np.array([0.0, 0.0, BIG, -BIG])
        self.bin_total = np.zeros(nbins)
        self.window = []
        self.irepeat = 0

    @classmethod
    def expand_args(cls, args, sim):
        """c_ID[*] / f_ID[n*m] / v_name[*m] value words expanded as LAMMPS's constructor does."""
        start = 6
        return expand_words(args, start, value_span(args, start, ATTRIBUTES), sim, prescan_mode(args, start))

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        nevery, nrepeat, nfreq = window_numbers("ave/histo", args, 7)
        lo, hi = lammps_float(args[3]), lammps_float(args[4])
        nbins = lammps_int(args[5])
        words, k = [], 6
        while k < len(args) and (args[k] in ATTRIBUTES or VALUE_RE.match(args[k])):
            if "*" in args[k]:  # a wildcard expand_args could not expand
                raise MdgpuError(f"Invalid fix ave/histo argument: {args[k]}")
            words.append(args[k])
            k += 1
        if not words:
            raise MdgpuError("No values in from computes, fixes, or variables used in fix ave/histo command")
        opts = dict(mode="scalar", ave="one", nwindow=0, beyond="ignore", start=0, file=None,
                    append=False, overwrite=False)
        titles = [None, None, None]
        while k < len(args):
            key = args[k]
            if key not in KEYWORDS:
                raise MdgpuError(f"Unknown fix ave/histo option: {key}")
            if key == "overwrite":
                opts["overwrite"] = True
                k += 1
                continue
            if k + 1 >= len(args):
                raise MdgpuError(f"Illegal fix ave/histo {key} command: missing argument(s)")
            arg = args[k + 1]
            if key in ("file", "append"):
                opts["file"], opts["append"] = arg, key == "append"
            elif key == "kind":
                raise MdgpuError("fix ave/histo keyword kind is not supported by mdgpu")
            elif key == "ave":
                opts["ave"], opts["nwindow"], extra = ave_mode("ave/histo", args, k,
                                                               "Unknown fix ave/histo ave option: {}")
                k += extra
            elif key == "start":
                opts["start"] = lammps_int(arg)
            elif key == "mode":
                if arg not in ("scalar", "vector"):
                    raise MdgpuError(f"Unknown fix ave/histo mode option: {arg}")
                opts["mode"] = arg
            elif key == "beyond":
                if arg not in ("ignore", "end", "extra"):
                    raise MdgpuError(f"Unknown fix ave/histo beyond option: {arg}")
                opts["beyond"] = arg
            else:
                titles[int(key[-1]) - 1] = arg
            k += 2
        check_window("ave/histo", nevery, nrepeat, nfreq)
        if opts["overwrite"] and opts["ave"] != "running":
            raise MdgpuError("Fix ave/histo overwrite keyword requires ave running setting")
        # LAMMPS checks neither lo < hi nor Nbin; an empty histogram cannot be binned here.
        if nbins <= 0 or hi == lo:
            raise MdgpuError("fix ave/histo needs hi != lo and Nbin > 0")
        return cls(fix_id, group, bit, nevery, nrepeat, nfreq, lo, hi, nbins, words, opts, tuple(titles))

    # --- checks (LAMMPS's constructor) ---------------------------------------------------
    def at_definition(self, sim, lattice_scale=None):
        self.inputs = []
        for w in self.words:
            if w in ATTRIBUTES:
                if self.mode == "scalar":
                    raise MdgpuError("fix ave/histo cannot process per-atom values in scalar mode")
                self.inputs.append(("atom", w, None))
                continue
            val = Value(w, "ave/histo")
            if self.mode == "scalar":
                val.check(sim, "ave/histo", self.nevery, "scalar")
                self.inputs.append(("scalar", w, val))
                continue
            src = val._source(sim, "ave/histo")
            if val.kind == "v":
                if sim.variables.style(val.id) != "vector":
                    raise MdgpuError(f"fix ave/histo variable {val.id} is not vector-style variable")
                self.inputs.append(("global", w, val))
            elif getattr(src, "peratom_flag", False) and not getattr(src, "vector_flag", False):
                cols = getattr(src, "size_peratom_cols", 0)
                if bool(val.index) != bool(cols) or val.index > cols:
                    what = "compute" if val.kind == "c" else "fix"
                    raise MdgpuError(f"Fix ave/histo {what} {val.id} does not calculate a per-atom "
                                     f"{'array' if val.index else 'vector'}")
                self.inputs.append(("peratom", w, val))
            else:
                val.check(sim, "ave/histo", self.nevery, "vector")
                self.inputs.append(("global", w, val))
        self.nvalid = self._next_valid(sim.step)
        if self.file is not None:
            self._open_file()

    def _open_file(self):
        self._open_output("ave/histo", self.file, self.append, self.titles,
                          [f"# Histogrammed data for fix {self.id}",
                           "# TimeStep Number-of-bins Total-counts Missing-counts Min-value Max-value",
                           "# Bin Coord Count Count/Total"])

    # --- run hooks ---------------------------------------------------------------------------
    def _sample_demand(self, sim):
        return values_demand(sim, [val for _, _, val in self.inputs if val is not None])

    def _bin(self, values):
        """LAMMPS's bin_one over many values: min/max of all, missing beyond lo/hi when ignored."""
        values = np.asarray(values, dtype=float).ravel()
        if not len(values):
            return
        st = self.stats
        st[2] = min(st[2], values.min())
        st[3] = max(st[3], values.max())
        below, above = values < self.lo, values > self.hi
        inside = ~(below | above)
        if self.beyond == "ignore":
            st[1] += below.sum() + above.sum()
        else:
            self.bins[0] += below.sum()
            self.bins[-1] += above.sum()
        if self.beyond == "extra":
            idx = np.minimum(((values[inside] - self.lo) * self.bininv).astype(np.int64), self.nbins - 3) + 1
        else:
            idx = np.minimum(((values[inside] - self.lo) * self.bininv).astype(np.int64), self.nbins - 1)
        np.add.at(self.bins, idx, 1.0)
        st[0] += inside.sum() + (0 if self.beyond == "ignore" else below.sum() + above.sum())

    def end_of_step(self, sim):
        step = sim.step
        if step != self.nvalid:
            return
        if self.irepeat == 0:
            self.stats = np.array([0.0, 0.0, BIG, -BIG])
            self.bins = np.zeros(self.nbins)
        sync_for(sim, [v for _, _, v in self.inputs if v is not None])
        st = sim.state
        if any(kind in ("atom", "peratom") for kind, _, _ in self.inputs):
            sim.backend.sync_to_host(st)
        sel = st.in_group(self.bit)
        for kind, word, val in self.inputs:
            if kind == "scalar":
                self._bin([val.scalar(sim, "ave/histo")])
            elif kind == "global":
                self._bin(val.column(sim, "ave/histo"))
            elif kind == "atom":
                arr, dim = ATTRIBUTES[word]
                self._bin(getattr(st, arr)[sel, dim])
            else:
                src = val._source(sim, "ave/histo")
                vals = np.asarray(src.peratom(sim), dtype=float)
                self._bin((vals[:, val.index - 1] if val.index else vals)[sel])
        if not self._window_done(step):
            return
        if self.ave == "one":
            self.stats_total, self.bin_total = self.stats.copy(), self.bins.copy()
        elif self.ave == "running":
            t = self.stats_total
            self.stats_total = np.array([t[0] + self.stats[0], t[1] + self.stats[1],
                                         min(t[2], self.stats[2]), max(t[3], self.stats[3])])
            self.bin_total = self.bin_total + self.bins
        else:
            self.window.append((self.stats.copy(), self.bins.copy()))
            self.window = self.window[-self.nwindow:]
            s = np.array([w[0] for w in self.window])
            self.stats_total = np.array([s[:, 0].sum(), s[:, 1].sum(), s[:, 2].min(), s[:, 3].max()])
            self.bin_total = np.sum([w[1] for w in self.window], axis=0)
        if self.fp is not None:
            self._write(step)

    def _write(self, step):
        fp = self.fp
        self._rewind()
        t = self.stats_total
        lines = [f"{step} {self.nbins} " + " ".join(shortest(x) for x in t)]
        for i in range(self.nbins):
            count = self.bin_total[i] if t[0] != 0.0 else 0.0
            frac = self.bin_total[i] / t[0] if t[0] != 0.0 else 0.0
            lines.append(f"{i + 1}" + c_format(" %g", self.coord[i]) + c_format(" %g", count)
                         + c_format(" %g", frac))
        fp.write("\n".join(lines) + "\n")
        fp.flush()

    # --- global values (0-based, LAMMPS's) ----------------------------------------------------
    def compute_vector(self, i=None, sim=None):
        if not isinstance(i, (int, np.integer)):
            return [float(x) for x in self.stats_total]
        return float(self.stats_total[i])

    def compute_array(self, i, j, sim=None):
        if j == 0:
            return float(self.coord[i])
        if j == 1:
            return float(self.bin_total[i])
        return float(self.bin_total[i] / self.stats_total[0]) if self.stats_total[0] != 0.0 else 0.0
