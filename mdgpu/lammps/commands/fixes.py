"""``fix`` and ``unfix``. A fix style is a class of mdgpu/fix registered under its LAMMPS name;
it parses its own arguments (``from_args``), so this module only looks the style up."""
from __future__ import annotations

from ... import styles
from ...errors import MdgpuError, NotSupportedError
from ...parse import illegal
from .common import LAMMPS_FIXES, _check_args


class FixCommands:
    def cmd_fix(self, args):
        _check_args(args, 3, "fix ID GROUP STYLE ...")
        fid, group, style = args[0], args[1], args[2]
        self._need_box()
        cls = styles.lookup("fix", style)
        if cls is None:
            if style in LAMMPS_FIXES:
                raise NotSupportedError(f"fix style {style} is not supported by mdgpu")
            raise MdgpuError(f"unknown fix style {style}")
        bit = self._group(group)
        fix = cls.from_args(fid, group, bit, args[3:])
        if hasattr(fix, "at_definition"):  # checks and lattice scaling LAMMPS makes at the fix command
            fix.at_definition(self.sim, self._lattice_scale("fix"))
        for k, f in enumerate(self.sim.fixes):
            if f.id == fid:
                if f.style != fix.style:
                    raise MdgpuError(f"fix ID {fid} is already in use by a fix {f.style}; unfix it first")
                self.sim.fixes[k] = fix  # LAMMPS replaces a fix with the same ID and style
                return
        self.sim.fixes.append(fix)

    def cmd_unfix(self, args):
        _check_args(args, 1, "unfix ID")
        illegal(args, 1, 1, "unfix")
        n = len(self.sim.fixes)
        self.sim.fixes = [f for f in self.sim.fixes if f.id != args[0]]
        if len(self.sim.fixes) == n:
            raise MdgpuError(f"could not find fix ID {args[0]} to delete")
