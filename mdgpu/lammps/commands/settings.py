"""Global settings: units, styles, timestep, variables, print."""
from __future__ import annotations

import numpy as np

from ...domain import check_tilt, set_initial_box
from ...errors import MdgpuError, NotSupportedError
from ...state import BOUNDARY_STYLES, Box
from ...units import UNITS
from ...parse import illegal, nargs
from .common import _check_args, _finite


class SettingsCommands:
    def cmd_units(self, args):
        nargs(args, 1, "units")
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
        if args[0] == "atomic" and len(args) > 1:
            raise MdgpuError("Invalid atom_style command")
        self._no_box("atom_style")
        if args[0] != "atomic":
            raise NotSupportedError(f"atom_style {args[0]} is not supported by mdgpu (only atomic)")

    def cmd_dimension(self, args):
        if len(args) != 1:
            raise MdgpuError("Dimension command expects exactly 1 argument")
        if self.sim.state is not None:
            raise MdgpuError("Dimension command after simulation box is defined")
        if args[0] not in ("2", "3"):
            raise MdgpuError(f"Invalid dimension argument: {args[0]}")
        self.sim.dimension = int(args[0])

    def cmd_boundary(self, args):
        """``boundary X Y Z``: per dimension one style for both faces or two (lo, hi), of p f s m."""
        if self.sim.state is not None:
            raise MdgpuError("Boundary command after simulation box is defined")
        if len(args) != 3:
            raise MdgpuError(f"Illegal boundary command: expected 3 arguments but found {len(args)}")
        faces = []
        for word in args:
            # As LAMMPS: the first character is the lo face, the second (if any) the hi face.
            pair = (word[0], word[0] if len(word) == 1 else word[1])
            for c in pair:
                if c not in BOUNDARY_STYLES:
                    raise MdgpuError(f"Unknown boundary keyword: {c}")
            if (pair[0] == "p") != (pair[1] == "p"):
                raise MdgpuError("Both sides of boundary must be periodic")
            faces.append(pair)
        self.boundary = tuple(faces)

    def _new_box(self, lo, hi, what, tilt=None):
        """The Box that create_box / read_data (``what``) make, with the script's dimension and
        boundary and LAMMPS's 2-D rules (z periodic, z extent straddling 0); ``tilt`` (xy,
        xz, yz) makes a triclinic box (see mdgpu.domain.check_tilt)."""
        boundary = getattr(self, "boundary", (("p", "p"),) * 3)
        dim = self.sim.dimension
        if dim == 2 and boundary[2][0] != "p":
            raise MdgpuError("Cannot run 2d simulation with nonperiodic Z dimension")
        if dim == 2 and (lo[2] >= 0.0 or hi[2] <= 0.0):
            raise MdgpuError(f"{what} zlo/zhi for 2d simulation must straddle 0.0")
        box = Box(np.array(lo, dtype=np.float64), np.array(hi, dtype=np.float64), dimension=dim, boundary=boundary)
        if tilt is not None:
            box.xy, box.xz, box.yz = (float(t) for t in tilt)
            box.triclinic = True
        set_initial_box(box)
        self._skew_warning = check_tilt(box)  # printed after the box line, as LAMMPS
        return box

    def _print_skew_warning(self):
        warning = getattr(self, "_skew_warning", None)
        if warning:
            self.out.print(warning)
        self._skew_warning = None

    def cmd_newton(self, args):
        _check_args(args, 1, "newton on|off")
        illegal(args, 1, 2, "newton")  # LAMMPS: one setting, or pair and bond settings
        for word in args:
            if word not in ("on", "off"):
                raise MdgpuError(f"expected on or off, got {word!r}")

    def cmd_echo(self, args):
        _check_args(args, 1, "echo none|screen|log|both")
        nargs(args, 1, "echo")
        if args[0] not in ("none", "screen", "log", "both"):
            raise MdgpuError(f"expected none, screen, log or both, got {args[0]!r}")
        self.echo = self.sim.output.echo_to = args[0]

    def cmd_timestep(self, args):
        illegal(args, 1, 1, "timestep")
        dt = _finite(args[0], "timestep")
        if dt <= 0.0:
            raise MdgpuError(f"timestep must be positive, got {args[0]}")
        self.sim.dt = dt

    def cmd_variable(self, args):
        _check_args(args, 2, "variable NAME STYLE ARGS")
        self.sim.regions = self.regions  # rmask()/grmask() of atom-style variables find them here
        self.vars.define(args[0], args[1], args[2:])

    def cmd_print(self, args):
        _check_args(args, 1, "print TEXT")
        text = args[0]
        for k in range(1, len(args), 2):
            # LAMMPS's print keywords; mdgpu writes the text to screen and log only
            if args[k] in ("file", "append", "screen", "universe"):
                raise NotSupportedError(f"print keyword {args[k]} is not supported by mdgpu")
            raise MdgpuError(f"Unknown print keyword: {args[k]}")
        from ..reader import substitute
        self.out.print(substitute(text, self.vars.text, self.vars.evaluate_formula))
