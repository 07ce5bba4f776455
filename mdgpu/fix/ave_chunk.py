"""``fix ID GROUP ave/chunk Nevery Nrepeat Nfreq chunkID value ... [keywords]``: LAMMPS's
per-chunk averages, sampled every Nevery steps, Nrepeat samples ending on each multiple of
Nfreq, written to ``file`` in LAMMPS's format (three comment lines, then per block a
``Timestep Number-of-chunks Total-count`` line and one ``  Chunk [OrigID] [Coord...] Ncount
value...`` line per chunk, numbers as C's %g or the ``format``).

Values: vx vy vz fx fy fz (per-chunk means), density/number and density/mass (per bin volume;
mass density times mv2d), mass, temp (mvv2e sum m v^2 / ((cdof + adof n) boltz)) and
``c_ID`` / ``c_ID[i]`` of per-atom computes. ``norm all`` (default) divides sums over all
samples by the total count, ``sample`` averages per-sample means, ``none`` per-sample sums;
``ave one|running|window M`` combines Nfreq blocks as LAMMPS.

Sampling reads the host copy of the state (the cuda backend copies it on sampling steps
only); the averaging is numpy over storage order. No value needs energy or virial, so the
fix asks the force evaluation for nothing unless a ``c_`` compute does.
"""
from __future__ import annotations

import numpy as np

from ..compute._peratom_refs import atom_variable, check_column, peratom_source, refs_demand
from ..compute.chunk_atom import find_chunk
from ..errors import MdgpuError, NotSupportedError
from ..parse import integer, number
from ..styles import fix_style
from ._sampling import OutputFile, SamplingWindow, c_format, shortest
from ._values import expand_words
from .base import Fix

ATTRS = {"vx": ("v", 0), "vy": ("v", 1), "vz": ("v", 2), "fx": ("f", 0), "fy": ("f", 1), "fz": ("f", 2)}
KINDS = ("density/number", "density/mass", "mass", "temp")


@fix_style("ave/chunk")
class FixAveChunk(SamplingWindow, OutputFile, Fix):
    def __init__(self, fix_id, group, bit, nevery, nrepeat, nfreq, chunk_id, values, opts):
        super().__init__(fix_id, group, bit)
        self.nevery, self.nrepeat, self.nfreq = nevery, nrepeat, nfreq
        self.global_freq = nfreq  # f_ID[i][j] is readable on multiples of Nfreq (LAMMPS's)
        self.chunk_id = chunk_id
        self.values = values          # [(word, kind, arg)]
        self.norm = opts["norm"]      # "all" | "sample" | "none"
        self.ave, self.nwindow = opts["ave"], opts["nwindow"]
        self.adof, self.cdof = opts["adof"], opts["cdof"]
        self.path, self.overwrite = opts["file"], opts["overwrite"]
        self.format = opts["format"]
        self.titles = opts["titles"]
        self.density = any(k in ("density/number", "density/mass") for _, k, _ in values)
        self.fp = None
        self.chunk = None
        self.nvalid = None
        self.nvalid_last = -1
        self.irepeat = 0
        self.normcount = 0
        self.nchunk = 0
        self._lockforever = False
        self._window = []
        self.count_total = self.values_total = None

    @classmethod
    def expand_args(cls, args, sim):
        """c_ID[*] / c_ID[n*m] value words expanded over per-atom columns (LAMMPS's mode 1)."""
        return expand_words(args, 4, len(args), sim, 1)

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        if len(args) < 4:
            raise MdgpuError("Illegal fix ave/chunk command: missing argument(s)")
        nums = []
        for word, name in zip(args[:3], ("nevery", "nrepeat", "nfreq")):
            v = integer(word, f"fix ave/chunk {name}")
            if v <= 0:
                raise MdgpuError(f"Illegal fix ave/chunk {name} value: {word}")
            nums.append(v)
        nevery, nrepeat, nfreq = nums
        if nfreq % nevery or nrepeat * nevery > nfreq:
            raise MdgpuError("Inconsistent fix ave/chunk nevery/nrepeat/nfreq values")
        chunk_id = args[3]
        values, k = [], 4
        while k < len(args):
            w = args[k]
            if w in ATTRS:
                values.append((w, "attr", ATTRS[w]))
            elif w in KINDS:
                values.append((w, w, None))
            elif w.startswith("c_"):
                name, index = w[2:], 0
                if "[" in name:
                    if not name.endswith("]"):
                        raise MdgpuError(f"Illegal fix ave/chunk value {w}")
                    name, idx = name[:-1].split("[", 1)
                    if "*" in idx:  # a wildcard expand_args could not expand
                        raise MdgpuError(f"Unknown fix ave/chunk data value: {w}")
                    index = integer(idx, "compute column")
                values.append((w, "compute", (name, index)))
            elif w.startswith("v_") and "[" not in w:
                values.append((w, "variable", w[2:]))
            elif w.startswith(("f_", "v_")):
                raise NotSupportedError(f"fix ave/chunk value {w} is not supported by mdgpu")
            else:
                break
            k += 1
        if not values:
            raise MdgpuError("No values in fix ave/chunk command")
        opts = dict(norm="all", ave="one", nwindow=0, adof=None, cdof=0.0, file=None, overwrite=False,
                    format=" %g", titles=[None, None, None])
        while k < len(args):
            key = args[k]
            if key == "overwrite":
                opts["overwrite"] = True
                k += 1
                continue
            if key not in ("norm", "ave", "bias", "adof", "cdof", "file", "format", "title1", "title2", "title3"):
                raise MdgpuError(f"Unknown fix ave/chunk keyword {key}")
            if k + 2 > len(args):
                raise MdgpuError(f"Illegal fix ave/chunk command: missing value for keyword {key}")
            val = args[k + 1]
            if key == "norm":
                if val not in ("all", "sample", "none"):
                    raise MdgpuError(f"Unknown fix ave/chunk norm mode: {val}")
                opts["norm"] = val
            elif key == "ave":
                if val not in ("one", "running", "window"):
                    raise MdgpuError(f"Unknown fix ave/chunk ave mode: {val}")
                opts["ave"] = val
                if val == "window":
                    if k + 3 > len(args):
                        raise MdgpuError("Illegal fix ave/chunk command: missing number of windows")
                    n = integer(args[k + 2], "fix ave/chunk number of windows")
                    if n <= 0:
                        raise MdgpuError(f"Illegal fix ave/chunk number of windows: {args[k + 2]}")
                    opts["nwindow"] = n
                    k += 1
            elif key == "bias":
                raise NotSupportedError("fix ave/chunk keyword bias is not supported by mdgpu")
            elif key == "adof":
                opts["adof"] = number(val, "fix ave/chunk adof")
            elif key == "cdof":
                opts["cdof"] = number(val, "fix ave/chunk cdof")
            elif key == "file":
                opts["file"] = val
            elif key == "format":
                opts["format"] = val  # used as given: LAMMPS adds no separator
            else:
                opts["titles"][int(key[-1]) - 1] = val
            k += 2
        if opts["overwrite"] and opts["ave"] != "running":
            raise MdgpuError("Illegal fix ave/chunk command: overwrite needs ave running")
        return cls(fix_id, group, bit, nevery, nrepeat, nfreq, chunk_id, values, opts)

    # --- definition-time checks (LAMMPS's constructor) ------------------------------------
    def at_definition(self, sim, spacing=None):
        self.chunk = find_chunk(sim, self.chunk_id, "fix ave/chunk")
        if self.adof is None:
            self.adof = float(sim.state.box.dimension)
        expanded = []
        for word, kind, arg in self.values:
            if kind == "compute":
                name, index = arg
                _, cols, prefix = peratom_source(sim, "c", name, "fix ave/chunk")
                check_column(prefix, index, cols)
            elif kind == "variable":
                atom_variable(sim, arg, "fix ave/chunk")
            expanded.append((word, kind, arg))
        self.values = expanded
        if self.nrepeat > 1 or self.ave in ("running", "window"):
            self.chunk.lockcount += 1
        if self.path is not None:
            self._open_file()
        self.nvalid = self._next_valid(sim.step)

    def _open_file(self):
        try:
            self.fp = open(self.path, "w")
        except OSError:
            raise MdgpuError(f"Cannot open fix ave/chunk file {self.path}") from None
        t1, t2, t3 = self.titles
        fp = self.fp
        fp.write((t1 if t1 is not None else f"# Chunk-averaged data for fix {self.id} and group {self.group}") + "\n")
        fp.write((t2 if t2 is not None else "# Timestep Number-of-chunks Total-count") + "\n")
        if t3 is not None:
            fp.write(t3 + "\n")
        else:
            cols = " ".join(f"Coord{i + 1}" for i in range(self.chunk.ncoord))
            head = "# Chunk" + (" OrigID" if self.chunk.compress else "") + (" " + cols if cols else "") + " Ncount"
            fp.write(head + "".join(" " + w for w, _, _ in self.values) + "\n")
        fp.flush()
        self._filepos = fp.tell()

    # --- the run ------------------------------------------------------------------------
    def _sample_demand(self, sim):
        """The force evaluation's extra products on sampling steps: those of c_ computes."""
        return refs_demand(sim, [("c", arg[0]) if kind == "compute" else ("v", arg)
                                 for _, kind, arg in self.values if kind in ("compute", "variable")])

    def setup(self, sim):
        if self.chunk is None:
            self.at_definition(sim)
        self.chunk = find_chunk(sim, self.chunk_id, "fix ave/chunk")
        for _, kind, arg in self.values:
            if kind == "compute" and arg[0] not in sim.computes:
                raise MdgpuError(f"Compute ID {arg[0]} for fix ave/chunk does not exist")
            if kind == "variable":
                atom_variable(sim, arg, "fix ave/chunk")
        super().setup(sim)

    def end_of_step(self, sim):
        step = sim.step
        if step < self.nvalid_last or step > self.nvalid:
            raise MdgpuError("Invalid timestep reset for fix ave/chunk")
        if step != self.nvalid:
            return
        self.nvalid_last = self.nvalid
        chunk = self.chunk
        st = sim.state
        sim.backend.sync_to_host(st)
        nv = len(self.values)
        if self.irepeat == 0:
            self.nchunk = chunk.setup_chunks(sim)
            self._allocate()
            if self.nrepeat > 1 and self.ave == "one":
                chunk.lock(self, step, step + (self.nrepeat - 1) * self.nevery)
            elif self.ave in ("running", "window") and not self._lockforever:
                chunk.lock(self, step, -1)
                self._lockforever = True
            self.count_many = np.zeros(self.nchunk)
            self.count_sum = np.zeros(self.nchunk)
            self.values_many = np.zeros((self.nchunk, nv))
        elif self.density:
            chunk.setup_chunks(sim)
        n = self.nchunk
        ichunk = chunk.compute_ichunk(sim)
        sel = st.in_group(self.bit) & (ichunk > 0)
        idx = ichunk[sel] - 1
        count_one = np.bincount(idx, minlength=n).astype(np.float64)[:n]
        values_one = np.zeros((n, nv))
        mass = None
        for j, (_, kind, arg) in enumerate(self.values):
            if kind == "attr":
                w = getattr(st, arg[0])[sel, arg[1]]
            elif kind == "density/number":
                w = np.ones(len(idx))
            elif kind in ("density/mass", "mass"):
                mass = st.per_atom_mass()[sel] if mass is None else mass
                w = mass
            elif kind == "temp":
                mass = st.per_atom_mass()[sel] if mass is None else mass
                v = st.v[sel]
                w = (v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1] + v[:, 2] * v[:, 2]) * mass
            elif kind == "variable":
                w = np.asarray(sim.variables.evaluate_atom(arg), dtype=np.float64)[sel]
            else:
                name, index = arg
                per = np.asarray(sim.computes[name].peratom(sim))
                w = (per if index == 0 else per[:, index - 1])[sel]
            values_one[:, j] = np.bincount(idx, weights=w, minlength=n)[:n]
        u = sim.units
        vol = chunk.chunk_volume_scalar
        kinds = [k for _, k, _ in self.values]
        if self.norm == "all":
            self.count_many += count_one
            self.values_many += values_one
        else:
            self.count_many = count_one.copy()
            for m in range(n):
                c = self.count_many[m]
                if c > 0.0:
                    for j, kind in enumerate(kinds):
                        if kind == "temp":
                            self.values_many[m, j] += u.mvv2e * values_one[m, j] / ((self.cdof + self.adof * c) * u.boltz)
                        elif kind == "density/number":
                            self.values_many[m, j] += values_one[m, j] / vol
                        elif kind == "density/mass":
                            self.values_many[m, j] += u.mv2d * (values_one[m, j] / vol)
                        elif self.norm == "none":
                            self.values_many[m, j] += values_one[m, j]
                        else:
                            self.values_many[m, j] += values_one[m, j] / c
                self.count_sum[m] += c
        if not self._window_done(step):
            return
        if self.nrepeat > 1 and self.ave == "one":
            chunk.unlock(self)
        repeat = float(self.nrepeat)
        if self.norm == "all":
            count_sum = self.count_many.copy()
            values_sum = self.values_many.copy()
            for m in range(n):
                c = count_sum[m]
                if c > 0.0:
                    for j, kind in enumerate(kinds):
                        if kind == "temp":
                            # cdof counts once per sample, as LAMMPS's
                            values_sum[m, j] *= u.mvv2e / ((repeat * self.cdof + self.adof * c) * u.boltz)
                        elif kind == "density/number":
                            values_sum[m, j] /= vol
                            values_sum[m, j] /= repeat
                        elif kind == "density/mass":
                            values_sum[m, j] /= vol
                            values_sum[m, j] *= u.mv2d / repeat
                        elif self.norm == "none":
                            values_sum[m, j] /= repeat
                        else:
                            values_sum[m, j] /= c
                count_sum[m] /= repeat
        else:
            values_sum = self.values_many / repeat
            count_sum = self.count_sum / repeat
        if self.ave == "one":
            self.values_total = values_sum.copy()
            self.count_total = count_sum.copy()
            self.normcount = 1
        elif self.ave == "running":
            self.values_total[:n] += values_sum
            self.count_total[:n] += count_sum
            self.normcount += 1
        else:
            # a running sum with the oldest block subtracted (LAMMPS's rounding, not a re-sum)
            if not self._window:
                self._window = [None] * self.nwindow
                self._iwindow, self._window_full = 0, False
            k = self._iwindow
            self.values_total[:n] += values_sum
            self.count_total[:n] += count_sum
            if self._window_full:
                self.values_total[:n] -= self._window[k][1]
                self.count_total[:n] -= self._window[k][0]
            self._window[k] = (count_sum.copy(), values_sum.copy())
            self._iwindow = (k + 1) % self.nwindow
            self._window_full = self._window_full or self._iwindow == 0
            self.normcount = self.nwindow if self._window_full else self._iwindow
        if self.fp is not None:
            self._write(step)

    def _allocate(self):
        n = self.nchunk
        if self.values_total is None or len(self.count_total) < n:
            self.count_total = np.zeros(n)
            self.values_total = np.zeros((n, len(self.values)))
            self._window = []
        # arrays may be longer than nchunk (LAMMPS grows but never shrinks them)

    def _write(self, step):
        fp, chunk, n = self.fp, self.chunk, self.nchunk
        if self.overwrite:
            fp.seek(self._filepos)
        ct = self.count_total[:n]
        total = 0.0
        for c in ct:  # in chunk order, as LAMMPS adds them
            total += float(c)
        lines = [f"{step} {n} {shortest(total)}\n"]
        coord = chunk.coord
        norm = self.normcount
        for m in range(n):
            head = f"  {m + 1}"
            if chunk.compress:
                cid = int(chunk.chunk_id[m])
                head += f" {cid}"
                row = cid - 1
            else:
                row = m
            for c in range(chunk.ncoord):
                head += " " + c_format("%g", coord[row, c])
            head += " " + c_format("%g", ct[m] / norm)
            lines.append(head + "".join(c_format(self.format, v / norm) for v in self.values_total[m]) + "\n")
        fp.write("".join(lines))
        fp.flush()
        if self.overwrite:
            fp.truncate()

    # LAMMPS's global array (size_array_rows_variable: rows past nchunk read 0)
    array_flag = True
    size_array_rows = 2**31 - 1

    @property
    def size_array_cols(self):
        chunk = self.chunk
        return (chunk.compress + chunk.ncoord if chunk is not None else 0) + 1 + len(self.values)

    def compute_array(self, i, j):
        """Row i, column j (0-based) of :meth:`array`; 0 before the first block or past nchunk."""
        if self.values_total is None or i >= self.nchunk:
            return 0.0
        return float(self.array()[i, j])

    def array(self, sim=None):
        """LAMMPS's global array of the fix: per chunk [OrigID] [coords] count values."""
        n, chunk = self.nchunk, self.chunk
        if self.values_total is None or not self.normcount:
            return np.zeros((n, chunk.compress + chunk.ncoord + 1 + len(self.values)))
        cols = []
        if chunk.compress:
            cols.append(chunk.chunk_id[:n].astype(np.float64)[:, None])
            rows = chunk.chunk_id[:n] - 1
        else:
            rows = np.arange(n)
        if chunk.ncoord:
            cols.append(chunk.coord[rows])
        cols.append((self.count_total[:n] / self.normcount)[:, None])
        cols.append(self.values_total[:n] / self.normcount)
        return np.hstack(cols)
