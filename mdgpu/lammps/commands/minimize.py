"""``minimize``, ``min_style`` and ``min_modify`` with LAMMPS's arguments, defaults and
refusals (the wording of LAMMPS's messages, including its "Illegal fix_modify command" for an
unknown min_modify keyword)."""
from __future__ import annotations

from ... import parse
from ...errors import MdgpuError, NotSupportedError
from ...minimize import MinSettings, minimize, styles
from ...minimize.settings import INTEGRATORS, LINES, NORMS
from ..min_output import fmt_number

# LAMMPS min styles mdgpu does not model (the manual's min_style list and package variants).
OTHER_MIN_STYLES = ("hftn", "spin", "spin/cg", "spin/lbfgs", "cg/kk", "sd/kk", "fire/kk",
                    "abcfire", "fire/old", "linesearch")
FIRE_FLOATS = ("dtgrow", "dtshrink", "alpha0", "alphashrink", "tmax", "tmin")
YESNO = {"yes": True, "on": True, "true": True, "1": True, "no": False, "off": False, "false": False, "0": False}


def _numeric(word):
    return parse.number(word)


def _inumeric(word):
    return parse.integer(word)


def _logical(word):
    if word.lower() not in YESNO:
        raise MdgpuError(f"Expected boolean parameter instead of '{word}' in input script or data file")
    return YESNO[word.lower()]


class MinimizeCommands:
    @property
    def min_settings(self) -> MinSettings:
        """The script's min_style and min_modify settings (kept between minimize commands)."""
        if "_min_settings" not in self.__dict__:
            self._min_settings = MinSettings()
        return self._min_settings

    def cmd_min_style(self, args):
        if not args:
            raise MdgpuError("Illegal min_style command")
        name = args[0]
        if name not in styles():
            if name in OTHER_MIN_STYLES:
                raise NotSupportedError(f"min_style {name} is not supported by mdgpu")
            raise MdgpuError(f"Unknown minimize style {name}")
        # LAMMPS makes a new minimizer: min_modify settings go back to their defaults.
        self._min_settings = MinSettings(style=name)

    def cmd_min_modify(self, args):
        if not args:
            raise MdgpuError("Illegal min_modify command")
        s = self.min_settings
        k = 0
        while k < len(args):
            key = args[k]
            if k + 2 > len(args):
                raise MdgpuError("Illegal min_modify command")
            word = args[k + 1]
            if key == "dmax":
                s.dmax = _numeric(word)
            elif key in FIRE_FLOATS:
                setattr(s, key, _numeric(word))
            elif key in ("delaystep", "vdfmax"):
                setattr(s, key, _inumeric(word))
            elif key in ("halfstepback", "initialdelay", "abcfire"):
                setattr(s, key, _logical(word))
            elif key == "integrator":
                if word not in INTEGRATORS:
                    raise MdgpuError("Illegal min_modify command")
                s.integrator = word
            elif key == "line":
                if word in ("spin_cubic", "spin_none"):
                    raise NotSupportedError(f"min_modify line {word} is not supported by mdgpu")
                if word not in LINES:
                    raise MdgpuError("Illegal min_modify command")
                s.line = word
            elif key == "norm":
                if word not in NORMS:
                    raise MdgpuError("Illegal min_modify command")
                s.norm = word
            else:
                # LAMMPS hands unknown keywords to the style, whose refusal names fix_modify.
                raise MdgpuError("Illegal fix_modify command")
            k += 2

    def cmd_minimize(self, args):
        if len(args) != 4:
            raise MdgpuError(f"Illegal minimize command: expected 4 arguments but found {len(args)}")
        if self.sim.state is None:
            raise MdgpuError("Minimize command before simulation box is defined")
        etol, ftol = _numeric(args[0]), _numeric(args[1])
        maxiter, maxeval = _inumeric(args[2]), _inumeric(args[3])
        if etol < 0.0:
            raise MdgpuError(f"Illegal minimize energy tolerance: {fmt_number(etol)}")
        if ftol < 0.0:
            raise MdgpuError(f"Illegal minimize force tolerance: {fmt_number(ftol)}")
        if self.sim.step + maxiter < 0:
            raise MdgpuError("Too many iterations")
        if self.skip_runs:
            maxiter = 0
        self.last_minimizer = minimize(self.sim, etol, ftol, maxiter, maxeval, self.min_settings)
