"""``fix`` and ``unfix``. A fix style is a class of mdgpu/fix registered under its LAMMPS name;
it parses its own arguments (``from_args``), so this module only looks the style up."""
from __future__ import annotations

from ... import styles
from ...errors import MdgpuError, NotSupportedError
from ...errors import OutputError
from ...textout import is_input
from ...parse import illegal
from .common import LAMMPS_FIXES, _check_args, _yesno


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
        self.sim.regions = self.regions  # fix wall/region finds its region here
        fargs = list(args[3:])
        if hasattr(cls, "expand_args"):  # c_ID[*] wildcards, as LAMMPS's constructors expand them
            fargs = cls.expand_args(fargs, self.sim)
        fix = cls.from_args(fid, group, bit, fargs)
        # fix print / ave/* file F: never a file the script read (checked before it opens)
        out = getattr(fix, "file", None) or getattr(fix, "path", None)
        if isinstance(out, str) and is_input(out, self.protect):
            raise OutputError(f"fix {style} file {out} is an input file; refusing to overwrite it")
        if hasattr(fix, "at_definition"):  # checks and lattice scaling LAMMPS makes at the fix command
            from .computes import thermo_computes
            thermo_computes(self.sim)  # fix ave/* may name thermo_temp/press/pe, which exist from the start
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
        for f in self.sim.fixes:
            if f.id == args[0] and hasattr(f, "on_unfix"):
                f.on_unfix(self.sim)  # fix property/atom takes its per-atom properties with it
        self.sim.fixes = [f for f in self.sim.fixes if f.id != args[0]]
        if len(self.sim.fixes) == n:
            raise MdgpuError(f"could not find fix ID {args[0]} to delete")

    def cmd_fix_modify(self, args):
        """``fix_modify ID temp CID ...``: thermostats take their temperature from a compute
        (fix nvt, temp/rescale, langevin); ``energy yes|no`` for the fixes whose energy LAMMPS
        lets into pe (walls, spring, spring/self: ``energy_global_flag``); other keywords as
        LAMMPS refuses them for fixes that do not support them; ``virial yes|no`` for the
        fixes whose virial LAMMPS lets into the pressure (walls, addforce: ``virial_global_flag``)."""
        _check_args(args, 2, "fix_modify ID keyword value ...")
        fix = next((f for f in self.sim.fixes if f.id == args[0]), None)
        if fix is None:
            raise MdgpuError(f"Could not find fix_modify ID {args[0]}")
        from .computes import thermo_computes
        thermo_computes(self.sim)
        k = 1
        while k < len(args):
            key = args[k]
            if key == "temp" and hasattr(fix, "modify_temp"):
                if k + 1 >= len(args):
                    raise MdgpuError("Illegal fix_modify command")
                fix.modify_temp(self.sim, args[k + 1])
            elif key == "press" and hasattr(fix, "modify_press"):
                if k + 1 >= len(args):
                    raise MdgpuError("Illegal fix_modify command")
                fix.modify_press(self.sim, args[k + 1])
            elif key == "energy" and getattr(fix, "energy_global_flag", False):
                if k + 1 >= len(args):
                    raise MdgpuError("Illegal fix_modify command")
                fix.thermo_energy = _yesno(args[k + 1], "energy")
            elif key == "virial" and getattr(fix, "virial_global_flag", False):
                if k + 1 >= len(args):
                    raise MdgpuError("Illegal fix_modify command")
                fix.thermo_virial = _yesno(args[k + 1], "virial")
            elif key in ("energy", "virial", "respa", "dynamic/dof", "bodyforces", "colname", "temp", "press"):
                raise MdgpuError(f"Fix {fix.id} {fix.style} does not support fix_modify {key} command")
            else:
                raise MdgpuError(f"Fix {fix.id} {fix.style} does not support fix_modify {key} command")
            k += 2
