"""``fix ID GROUP ave/time Nevery Nrepeat Nfreq values... [keywords]``: LAMMPS's time
averages of global scalars (mode scalar) or global vectors (mode vector) of computes, fixes
and variables.

Every Nevery steps within the Nrepeat samples that end on each multiple of Nfreq the values
are summed; on the Nfreq step their mean is combined (ave one | running | window M), written
to the file in LAMMPS's layout and held as the fix's global scalar/vector/array (f_ID,
f_ID[i], f_ID[i][j], LAMMPS's compute_scalar/compute_vector/compute_array semantics).
The fix asks for energy/virial (``demand_at``) on exactly the steps it samples, when a value
needs them. Sampling reads each compute once (its per-step cache) and only the printed
numbers come to the host.
"""
from __future__ import annotations

import numpy as np

from ..errors import MdgpuError
from ..styles import fix_style
from ._sampling import (OutputFile, SamplingWindow, ave_mode, c_format, check_window, lammps_int,
                        values_demand, window_numbers)
from ._values import expand_words, parse_values, prescan_mode, sync_for, value_span
from .base import Fix

KEYWORDS = ("colname", "file", "append", "ave", "start", "off", "mode", "overwrite", "format",
            "title1", "title2", "title3")


@fix_style("ave/time")
class FixAveTime(SamplingWindow, OutputFile, Fix):
    style = "ave/time"
    # f_ID reads the stored averages (its samples copy what they need: _values.sync_for)
    reads_host_state = False

    def __init__(self, fix_id, group, bit, nevery, nrepeat, nfreq, values, ave="one", nwindow=0,
                 start=0, mode="scalar", off=(), file=None, append=False, overwrite=False,
                 fmt=None, titles=(None, None, None)):
        super().__init__(fix_id, group, bit)
        self.nevery, self.nrepeat, self.nfreq = nevery, nrepeat, nfreq
        self.values, self.ave, self.nwindow, self.startstep = values, ave, nwindow, start
        self.mode, self.offcol = mode, set(off)
        self.file, self.append, self.overwrite = file, append, overwrite
        self.format = " %g" if fmt is None else fmt  # a user format is written as given
        self.titles = titles
        self.global_freq = nfreq
        self.fp = None
        self.norm = 0
        self.irepeat = 0
        self.nvalid = None
        self.nvalid_last = -1
        self.scalar_flag = self.vector_flag = self.array_flag = False
        self.size_vector = self.size_array_rows = self.size_array_cols = 0
        self.extscalar = self.extvector = self.extarray = False
        self.extlist = None
        self.size_vector_variable = False

    @classmethod
    def expand_args(cls, args, sim):
        """c_ID[*] / f_ID[n*m] / v_name[*m] value words expanded as LAMMPS's constructor does."""
        start = 3
        return expand_words(args, start, value_span(args, start), sim, prescan_mode(args, start))

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        nevery, nrepeat, nfreq = window_numbers("ave/time", args)
        values, k = parse_values(args, 3, "ave/time")
        if not values:
            raise MdgpuError("No values from computes, fixes, or variables used in fix ave/time command")
        opts = dict(ave="one", nwindow=0, start=0, mode="scalar", off=[], file=None, append=False,
                    overwrite=False, fmt=None)
        titles = [None, None, None]
        while k < len(args):
            key = args[k]
            if key not in KEYWORDS:
                raise MdgpuError(f"Unknown fix ave/time keyword {key}")
            if k + 1 >= len(args):
                raise MdgpuError(f"Illegal fix ave/time {key} command: missing argument(s)")
            arg = args[k + 1]
            if key in ("file", "append"):
                opts["file"], opts["append"] = arg, key == "append"
            elif key == "ave":
                opts["ave"], opts["nwindow"], extra = ave_mode("ave/time", args, k,
                                                               "Unknown fix ave/time ave keyword {}")
                k += extra
            elif key == "start":
                opts["start"] = lammps_int(arg)
            elif key == "mode":
                if arg not in ("scalar", "vector"):
                    raise MdgpuError(f"Unknown fix ave/time mode {arg}")
                opts["mode"] = arg
            elif key == "off":
                opts["off"].append(lammps_int(arg))
            elif key == "overwrite":
                opts["overwrite"] = True
                k -= 1  # takes no argument
            elif key == "format":
                opts["fmt"] = arg
            elif key == "colname":
                raise MdgpuError("fix ave/time keyword colname is not supported by mdgpu")
            else:
                titles[int(key[-1]) - 1] = arg
            k += 2
        for col in opts["off"]:
            if col <= 0 or col > len(values):
                raise MdgpuError(f"Invalid fix ave/time off column: {col}")
        check_window("ave/time", nevery, nrepeat, nfreq)
        if opts["overwrite"] and opts["ave"] != "running":
            raise MdgpuError("Fix ave/time overwrite keyword requires ave running setting")
        return cls(fix_id, group, bit, nevery, nrepeat, nfreq, values, ave=opts["ave"],
                   nwindow=opts["nwindow"], start=opts["start"], mode=opts["mode"],
                   off=[c - 1 for c in opts["off"]], file=opts["file"], append=opts["append"],
                   overwrite=opts["overwrite"], fmt=opts["fmt"], titles=tuple(titles))

    # --- LAMMPS's constructor checks, flags and the file header -------------------------
    def at_definition(self, sim, lattice_scale=None):
        for v in self.values:
            v.check(sim, "ave/time", self.nevery, self.mode)
        self.ext = [v.extensive(sim) for v in self.values]
        self.nrows = None
        # Rows of the global vector/array as f_ID[i] reads them. Vector-style variables have
        # no length before a run: LAMMPS then fixes these rows at 1 (the file has them all).
        self.global_rows = None
        if self.mode == "vector" and all(v.kind == "v" for v in self.values):
            self.global_rows = 1
            self.size_vector_variable = True
            if len(self.values) == 1:
                self.vector_flag, self.size_vector = True, 1
            else:
                self.array_flag, self.size_array_rows, self.size_array_cols = True, 1, len(self.values)
        else:
            self._allocate(sim)
        self.iwindow, self.window_full = 0, False
        self.nvalid = self._next_valid(sim.step)
        if self.file is not None:
            self._open_file()

    def _allocate(self, sim):
        """Flags, sizes and sums: LAMMPS's constructor, once the vector length is known."""
        nv, ext = len(self.values), self.ext
        if self.mode == "vector":
            lengths = [v.length(sim) for v in self.values]
            if any(n != lengths[0] for n in lengths):
                raise MdgpuError("Fix ave/time columns have inconsistent lengths")
            self.nrows = lengths[0]
            if self.global_rows is None:
                self.global_rows = self.nrows
        if self.mode == "scalar":
            if nv == 1:
                self.scalar_flag, self.extscalar = True, ext[0]
            else:
                # LAMMPS's extvector -1 + extlist: here the list itself (what thermo reads)
                self.vector_flag, self.size_vector = True, nv
                self.extvector, self.extlist = list(ext), list(ext)
            self.total = np.zeros(nv)
            self.window = np.zeros((self.nwindow, nv)) if self.ave == "window" else None
        else:
            if nv == 1:
                self.vector_flag, self.size_vector, self.extvector = True, self.global_rows, ext[0]
            else:
                if any(e != ext[0] for e in ext):
                    raise MdgpuError("Fix ave/time cannot set output array intensive/extensive from these inputs")
                self.array_flag, self.size_array_rows, self.size_array_cols = True, self.global_rows, nv
                self.extarray = ext[0]
            self.total = np.zeros((self.nrows, nv))
            self.window = np.zeros((self.nwindow, self.nrows, nv)) if self.ave == "window" else None

    def _open_file(self):
        names = "".join(" " + v.word for v in self.values)
        head = [f"# Time-averaged data for fix {self.id}"]
        if self.mode == "scalar":
            head.append("# TimeStep" + names)
        else:
            head += ["# TimeStep Number-of-rows", "# Row" + names]
        self._open_output("ave/time", self.file, self.append, self.titles, head)

    # --- run hooks ------------------------------------------------------------------------
    def setup(self, sim):
        for v in self.values:  # LAMMPS's init: the inputs must still exist
            v._source(sim, "ave/time")
        if self.mode == "vector" and self.nrows is None:
            sync_for(sim, self.values)
            self._allocate(sim)
        super().setup(sim)

    def _sample_demand(self, sim):
        return values_demand(sim, self.values)

    def end_of_step(self, sim):
        step = sim.step
        if step < self.nvalid_last or step > self.nvalid:
            raise MdgpuError("Invalid timestep reset for fix ave/time")
        if step != self.nvalid:
            return
        self.nvalid_last = self.nvalid
        sync_for(sim, self.values)
        if self.mode == "scalar":
            sample = np.array([v.scalar(sim, "ave/time") for v in self.values])
        else:
            sample = np.stack([v.column(sim, "ave/time", self.nrows) for v in self.values], axis=1)
        if self.irepeat == 0:
            self.accum = np.zeros_like(sample)
        for j in range(len(self.values)):
            if j in self.offcol:
                self.accum[..., j] = sample[..., j]
            else:
                self.accum[..., j] += sample[..., j]
        if not self._window_done(step):
            return
        mean = self.accum.copy()
        for j in range(len(self.values)):
            if j not in self.offcol:
                mean[..., j] /= self.nrepeat
        if step >= self.startstep:
            if self.ave == "one":
                self.total = mean.copy()
                self.norm = 1
            elif self.ave == "running":
                self.total = self.total + mean
                self.norm += 1
            else:
                self.total = self.total + mean
                if self.window_full:
                    self.total = self.total - self.window[self.iwindow]
                self.window[self.iwindow] = mean
                self.iwindow += 1
                if self.iwindow == self.nwindow:
                    self.iwindow, self.window_full = 0, True
                self.norm = self.nwindow if self.window_full else self.iwindow
        for j in self.offcol:
            self.total[..., j] = self.norm * mean[..., j]
        if self.fp is not None:
            self._write(step)

    def _write(self, step):
        fp = self.fp
        self._rewind()
        out = self.total / self.norm if self.norm else self.total
        if self.mode == "scalar":
            fp.write(str(step) + "".join(c_format(self.format, x) for x in out) + "\n")
        else:
            rows = [f"{step} {self.nrows}"]
            rows += [str(i + 1) + "".join(c_format(self.format, x) for x in out[i]) for i in range(self.nrows)]
            fp.write("\n".join(rows) + "\n")
        fp.flush()

    # --- global values (LAMMPS's compute_scalar/compute_vector/compute_array, 0-based) -----
    def compute_scalar(self, sim=None):
        return float(self.total[0] / self.norm) if self.norm else 0.0

    def compute_vector(self, i=None, sim=None):
        """Entry i (0-based, LAMMPS's); called with the simulation instead of an index, the
        whole global vector."""
        if not isinstance(i, (int, np.integer)):
            return [self.compute_vector(k) for k in range(self.size_vector)]
        if self.mode == "scalar":
            if i >= len(self.values):
                return 0.0
            return float(self.total[i] / self.norm) if self.norm else 0.0
        if self.nrows is None or i >= self.global_rows:
            return 0.0
        return float(self.total[i, 0] / self.norm) if self.norm else 0.0

    def compute_array(self, i, j, sim=None):
        if self.nrows is None or i >= self.global_rows:
            return 0.0
        return float(self.total[i, j] / self.norm) if self.norm else 0.0
