"""``dump ID group xtc N FILE``: GROMACS XTC trajectories as LAMMPS's dump xtc writes them.

Frames carry the step, the time (step * dt * tfactor), the box as three basis vectors and the
coordinates of the group's atoms in id order, scaled by sfactor and stored to 1/precision by
the XTC compression. Defaults as LAMMPS's: precision 1000, unwrap no, sfactor / tfactor
convert the unit style's lengths to nm and times to ps (1 and 1 for units lj, with LAMMPS's
warning). The compression is MDAnalysis's XTC writer (the ``analysis`` extra); each frame is
encoded on its own and appended through the dump's one-frame-at-a-time write, so a frame is
on disk whole or not at all, and a run after ``close()`` goes on appending.
"""
from __future__ import annotations

import os
import tempfile

import numpy as np

from .. import parse
from ..errors import MdgpuError, optional_import
from .dump import Dump

PRECISIONS = (10.0, 100.0, 1000.0, 10000.0, 100000.0, 1000000.0)
MAXSMALLINT = 2**31 - 1


class XTCDump(Dump):
    style = "xtc"

    def __init__(self, dump_id, every, path, sim, protect=(), warn=None):
        super().__init__(dump_id, every, path, protect)
        self._xtc = optional_import("MDAnalysis.lib.formats.libmdaxdr", "analysis", "dump xtc").XTCFile
        self.sort_id = True
        self.unwrap = False
        self.precision = 1000.0
        self.sim = sim  # its timestep when a frame is written (LAMMPS's update->dt)
        units = sim.units
        if units.name == "lj":
            self.sfactor = self.tfactor = 1.0
            if warn is not None:
                warn("No automatic unit conversion to XTC file format conventions possible for units lj")
        else:
            self.sfactor = 0.1 / units.angstrom
            self.tfactor = 0.001 / units.femtosecond
        self._scratch = None

    def modify(self, key, values):
        """dump_modify keywords of dump xtc; returns how many values it used (0: not ours)."""
        if key == "unwrap":
            self.unwrap = parse.yesno(values[0], "dump_modify unwrap")
            return 1
        if key == "precision":
            p = parse.number(values[0], "dump_modify precision")
            if not any(abs(p - q) <= 1e-5 for q in PRECISIONS):
                raise MdgpuError("Illegal dump_modify command")
            self.precision = p
            return 1
        if key in ("sfactor", "tfactor"):
            v = parse.number(values[0], f"dump_modify {key}")
            if v <= 0.0:
                raise MdgpuError(f"Illegal dump_modify {key} value (must be > 0.0)")
            setattr(self, key, v)
            return 1
        if key == "sort" and values[0] != "id":
            raise MdgpuError("Dump xtc requires sorting by atom ID")
        return 0

    def _box(self, box):
        s = self.sfactor
        lx, ly, lz = (s * float(v) for v in box.lengths)
        m = np.zeros((3, 3), dtype=np.float32)
        m[0, 0], m[1, 1], m[2, 2] = lx, ly, lz
        if getattr(box, "triclinic", False):
            m[1, 0], m[2, 0], m[2, 1] = s * box.xy, s * box.xz, s * box.yz
        return m

    def _coords(self, state, order):
        x = state.x[order]
        if self.unwrap:  # LAMMPS's sums, in its order
            box = state.box
            img = state.image[order].astype(np.float64)
            lx, ly, lz = (float(v) for v in box.lengths)
            x = x.copy()
            if getattr(box, "triclinic", False):
                x[:, 0] = x[:, 0] + img[:, 0] * lx + img[:, 1] * box.xy + img[:, 2] * box.xz
                x[:, 1] = x[:, 1] + img[:, 1] * ly + img[:, 2] * box.yz
                x[:, 2] = x[:, 2] + img[:, 2] * lz
            else:
                x += img * np.array([lx, ly, lz])
        return (self.sfactor * x).astype(np.float32)

    def write(self, state, step):
        if step > MAXSMALLINT:
            raise MdgpuError("Too big a timestep for dump xtc")
        self.last_step = step
        order = self._order(state)
        if self._scratch is None:  # the frame is encoded here, then appended to the dump
            fd, self._scratch = tempfile.mkstemp(prefix="mdgpu-xtc-", suffix=".xtc")
            os.close(fd)
        with self._xtc(self._scratch, "w") as f:
            f.write(self._coords(state, order), self._box(state.box), int(step),
                    float(step * self.tfactor * self.sim.dt), float(self.precision))
        with open(self._scratch, "rb") as f:
            frame = f.read()
        self._emit(frame)

    def close(self):
        super().close()
        scratch, self._scratch = self._scratch, None
        if scratch is not None:
            try:
                os.unlink(scratch)
            except OSError:
                pass
