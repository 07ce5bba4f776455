"""``write_restart``, ``read_restart`` and ``restart``, with LAMMPS's rules for scripts.

The file is mdgpu's own (mdgpu.restart: a zip of JSON and .npy arrays, versioned), not
LAMMPS's binary format. ``read_restart`` restores what LAMMPS's does (units, dimension,
timestep, step, box, atoms, groups, masses, pair style and coefficients) and leaves fixes,
computes, neighbour and thermo settings and dumps to the script. A fix re-specified with the
same ID and style takes the state LAMMPS keeps for it (fix nvt's chain); fix langevin
re-seeds from its command, as in LAMMPS. The next run then keeps the saved storage order and
neighbour list, so fix nve (and fix nvt re-specified with the same settings) continue bit
for bit when the restart step was a thermo step (see mdgpu.restart).
"""
from __future__ import annotations

import glob
import os
import re

from ... import restart as rst
from ... import styles
from ...errors import MdgpuError, NotSupportedError
from ..storage_order import LammpsStorageOrder
from ..thermo_output import LammpsThermo
from .common import _check_args, _int

rst.register("reporter", "lammps", LammpsThermo)
rst.register("order_tracker", "lammps", LammpsStorageOrder)


def _check_name(name, cmd):
    if "%" in name:
        raise NotSupportedError(f"{cmd} with % (one file per processor) is not supported by mdgpu")
    if ".mpiio" in name:
        raise NotSupportedError(f"{cmd} with MPI-IO files is not supported by mdgpu")


def _keywords(args, cmd):
    if args:
        if args[0] in ("fileper", "nfile"):
            raise NotSupportedError(f"{cmd} keyword {args[0]} is not supported by mdgpu")
        raise MdgpuError(f"Illegal {cmd} command: unknown keyword {args[0]}")


class RestartWriter:
    """``restart N ...`` as a dump-like writer: due on multiples of N during a run, never on
    a run's first step (LAMMPS's rule); ``files`` = (root,) with * or .STEP, or two names
    written in turn."""

    id = "(restart)"
    style = "restart"

    def __init__(self, sim, every, files):
        self.sim, self.every, self.files = sim, every, tuple(files)
        self.toggle = 0
        self.last_step = None

    def due(self, step):
        return step % self.every == 0 and step != self.sim._run_start and step != self.last_step

    def path(self, step):
        if len(self.files) == 2:
            name = self.files[self.toggle]
            self.toggle = 1 - self.toggle
            return name
        root = self.files[0]
        return root.replace("*", str(step)) if "*" in root else f"{root}.{step}"

    def write(self, state, step):
        self.last_step = step
        rst.write(self.sim, self.path(step))

    def close(self):
        pass


class RestartCommands:
    def cmd_write_restart(self, args):
        _check_args(args, 1, "write_restart FILE")
        self._need_box()
        _check_name(args[0], "write_restart")
        _keywords(args[1:], "write_restart")
        self._refuse_input(args[0])
        rst.write(self.sim, args[0].replace("*", str(self.sim.step)))

    def _refuse_input(self, path):
        for p in self.protect:
            if os.path.exists(path) and os.path.exists(p) and os.path.samefile(path, p):
                raise MdgpuError(f"restart file {path} is an input file; refusing to overwrite it")

    def cmd_read_restart(self, args):
        _check_args(args, 1, "read_restart FILE")
        if self.sim.state is not None:
            raise MdgpuError("Cannot read_restart after simulation box is defined")
        if len(args) > 1:
            if args[1] == "remap":
                raise NotSupportedError("read_restart keyword remap is not supported by mdgpu")
            raise MdgpuError(f"Illegal read_restart command: unknown keyword {args[1]}")
        path = args[0]
        _check_name(path, "read_restart")
        if "*" in path:
            path = self._latest(path)
        from ...restart import snapshot
        header, arrays = rst.read(path)
        if os.path.abspath(path) not in self.protect:
            self.protect.append(os.path.abspath(path))  # no output may overwrite it now
        styles.load("pair")
        styles.load("fix")
        sim = self.sim
        state = snapshot.build_state(header, arrays)
        pair = snapshot.build_pair(header, arrays)
        snapshot.apply_settings(sim, header, arrays, state, pair)
        snapshot.restore_tracker(sim, header, arrays)
        self.boundary = tuple(tuple(b) for b in state.box.boundary)
        saved = [(e, snapshot.build_fix(e, arrays)) for e in header["fixes"]
                 if e["restart_global"] and e["state"] is not None]
        sim.resume = rst.Resume(header, arrays, saved_fixes=saved, forces=False)
        lo, hi = state.box.lo, state.box.hi
        self.out.print(f"Reading restart file ...\n  restart file = {header.get('mdgpu', '?')} (mdgpu), "
                       f"format version {header['version']}\n  orthogonal box = ({lo[0]:.8g} {lo[1]:.8g} "
                       f"{lo[2]:.8g}) to ({hi[0]:.8g} {hi[1]:.8g} {hi[2]:.8g})\n  {state.natoms} atoms")
        self._box_created()

    @staticmethod
    def _latest(pattern):
        """LAMMPS's * in read_restart: the matching file with the largest step."""
        rx = re.compile("^" + re.escape(pattern).replace(r"\*", r"(\d+)") + "$")
        best = None
        for name in glob.glob(pattern.replace("*", "[0-9]*")):
            m = rx.match(name)
            if m and (best is None or int(m.group(1)) > best[0]):
                best = (int(m.group(1)), name)
        if best is None:
            raise MdgpuError(f"Found no restart file matching pattern {pattern}")
        return best[1]

    def cmd_restart(self, args):
        _check_args(args, 1, "restart 0 | restart N FILE [FILE2]")
        word = args[0]
        if word.startswith("v_"):
            raise NotSupportedError("restart with a variable interval is not supported by mdgpu")
        every = _int(word, "restart interval")
        if every < 0:
            raise MdgpuError(f"restart interval must not be negative, got {every}")
        sim = self.sim
        if every == 0:
            if len(args) > 1:
                raise MdgpuError("Illegal restart command: restart 0 takes no file names")
            sim.dumps = [d for d in sim.dumps if not isinstance(d, RestartWriter)]
            return
        if len(args) < 2:
            raise MdgpuError("Illegal restart command: restart N FILE [FILE2]")
        files = [a for a in args[1:3] if a not in ("fileper", "nfile")]
        _keywords(args[1 + len(files):], "restart")
        for name in files:
            _check_name(name, "restart")
            self._refuse_input(name)
        # One writer per mode (single file or toggling pair), as LAMMPS keeps both.
        mode = len(files)
        sim.dumps = [d for d in sim.dumps if not (isinstance(d, RestartWriter) and len(d.files) == mode)]
        sim.dumps.append(RestartWriter(sim, every, files))
