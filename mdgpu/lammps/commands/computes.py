"""``compute``, ``uncompute`` and ``compute_modify``. A compute style is a class of
mdgpu/compute registered under its LAMMPS name; it parses its own arguments (``from_args``).

LAMMPS creates three computes with the thermo output (thermo_temp = temp, thermo_press =
pressure thermo_temp, thermo_pe = pe, all on group all); :func:`thermo_computes` makes them
the first time anything needs them, so scripts can name, modify or replace them.
"""
from __future__ import annotations

import re

from ... import styles
from ...errors import MdgpuError, NotSupportedError
from .. import known_names
from .common import _check_args, _int

THERMO_COMPUTES = (("thermo_temp", "temp", []), ("thermo_press", "pressure", ["thermo_temp"]),
                   ("thermo_pe", "pe", []))
_ID = re.compile(r"^[A-Za-z0-9_]+$")


def thermo_computes(sim):
    """sim.computes with LAMMPS's thermo computes in front, made once per Simulation."""
    if not getattr(sim, "_thermo_computes_made", False):
        sim._thermo_computes_made = True
        made = {}
        for cid, style, args in THERMO_COMPUTES:
            cls = styles.lookup("compute", style)
            sim.computes, saved = made, sim.computes
            made[cid] = cls.from_args(cid, "all", 1, args, sim)
            sim.computes = saved
        made.update({k: v for k, v in sim.computes.items() if k not in made})
        sim.computes = made
    return sim.computes


class ComputeCommands:
    def cmd_compute(self, args):
        _check_args(args, 3, "compute ID GROUP STYLE ...")
        cid, group, style = args[0], args[1], args[2]
        if self.sim.state is None:
            raise MdgpuError("Compute command before simulation box is defined")
        computes = thermo_computes(self.sim)
        if not _ID.match(cid):
            raise MdgpuError(f"Compute ID {cid} must only have alphanumeric or underscore characters")
        if not self.sim.groups.exists(group):
            raise MdgpuError(f"Group ID {group} requested by compute {style} does not exist")
        if cid in computes:
            raise MdgpuError(f"Reuse of compute ID '{cid}'")
        cls = styles.lookup("compute", style)
        if cls is None:
            if known_names.kind_of("compute", style):
                raise NotSupportedError(f"compute style {style} is not supported by mdgpu")
            raise MdgpuError(f"Unrecognized compute style '{style}'")
        self.sim.regions = self.regions  # temp/region, reduce/region find their region here
        comp = cls.from_args(cid, group, self._group(group), list(args[3:]), self.sim)
        if hasattr(comp, "at_definition"):  # lattice scaling LAMMPS makes at the compute command
            comp.at_definition(self.sim, self._lattice_scale("compute"))
        computes[cid] = comp

    def cmd_uncompute(self, args):
        _check_args(args, 1, "uncompute ID")
        computes = thermo_computes(self.sim)
        if args[0] not in computes:
            raise MdgpuError(f"Could not find compute ID {args[0]} to delete")
        del computes[args[0]]

    def cmd_compute_modify(self, args):
        _check_args(args, 2, "compute_modify ID keyword value ...")
        computes = thermo_computes(self.sim)
        comp = computes.get(args[0])
        if comp is None:
            raise MdgpuError(f"Could not find compute_modify ID {args[0]}")
        k = 1
        while k < len(args):
            key = args[k]
            if key not in ("extra/dof", "dynamic/dof"):
                raise MdgpuError(f"Compute {comp.id} {comp.style} does not support compute_modify {key} command")
            if k + 1 >= len(args):
                raise MdgpuError("Illegal compute_modify command")
            value = _int(args[k + 1], "extra/dof") if key == "extra/dof" else _bool(args[k + 1])
            if hasattr(comp, "modify"):  # LAMMPS stores both for every compute; temperatures use them
                comp.modify(key, value)
            k += 2


def _bool(word):
    if word in ("yes", "on", "true", "1"):
        return True
    if word in ("no", "off", "false", "0"):
        return False
    raise MdgpuError(f"Expected boolean parameter instead of '{word}' in input script or data file")
