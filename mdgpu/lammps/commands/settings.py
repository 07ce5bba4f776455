"""Global settings: units, styles, timestep, variables, print."""
from __future__ import annotations

from ...errors import MdgpuError, NotSupportedError
from ...units import UNITS
from .common import _check_args, _finite


class SettingsCommands:
    def cmd_units(self, args):
        if len(args) != 1:
            raise MdgpuError(f"expected 1 argument but found {len(args)}")
        self._no_box("units")
        if args[0] not in UNITS:
            raise MdgpuError(f"unknown units style {args[0]}")
        # As LAMMPS's units command: the style's timestep and neighbour skin replace any set
        # before (thermo's norm default follows the style when the run starts).
        sim = self.sim
        sim.units = UNITS[args[0]]
        sim.dt = sim.units.dt
        sim.neighbor.skin = sim.units.skin

    def cmd_atom_style(self, args):
        _check_args(args, 1, "atom_style atomic")
        self._no_box("atom_style")
        if args[0] != "atomic":
            raise NotSupportedError(f"atom_style {args[0]} is not supported by mdgpu (only atomic)")

    def cmd_dimension(self, args):
        _check_args(args, 1, "dimension 3")
        self._no_box("dimension")
        if args[0] != "3":
            raise NotSupportedError(f"dimension {args[0]} is not supported by mdgpu (only 3)")

    def cmd_boundary(self, args):
        _check_args(args, 3, "boundary p p p")
        self._no_box("boundary")
        for a in args[:3]:
            if a != "p":
                raise NotSupportedError(f"boundary {a} is not supported by mdgpu (only periodic p p p)")

    def cmd_newton(self, args):
        _check_args(args, 1, "newton on|off")
        if args[0] not in ("on", "off"):
            raise MdgpuError(f"expected on or off, got {args[0]!r}")

    def cmd_echo(self, args):
        _check_args(args, 1, "echo none|screen|log|both")
        if args[0] not in ("none", "screen", "log", "both"):
            raise MdgpuError(f"expected none, screen, log or both, got {args[0]!r}")
        self.echo = args[0]

    def cmd_timestep(self, args):
        _check_args(args, 1, "timestep DT")
        dt = _finite(args[0], "timestep")
        if dt <= 0.0:
            raise MdgpuError(f"timestep must be positive, got {args[0]}")
        self.sim.dt = dt

    def cmd_variable(self, args):
        _check_args(args, 2, "variable NAME STYLE ARGS")
        self.vars.define(args[0], args[1], args[2:])

    def cmd_print(self, args):
        _check_args(args, 1, "print TEXT")
        text = args[0]
        from ..reader import substitute
        self.out.print(substitute(text, self.vars.text, self.vars.evaluate_formula))
