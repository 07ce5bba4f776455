"""``fix ID GROUP temp/berendsen TSTART TSTOP TDAMP``: every step (end_of_step) scale the
group's velocities by lamda = sqrt(1 + dt/Tdamp (T_target/T - 1)) (LAMMPS's Berendsen weak
coupling), T from the group's compute temp (dof = d n - d). The kinetic energy removed,
T (1 - lamda^2) dof kB / 2 per step, is tallied as ecouple, so econserve stays constant.

The factor is formed by the scalar program :func:`berendsen_step` on the backend (on cuda:
on the device) from the group's sum m v^2, so a step reads nothing back.
"""
from __future__ import annotations

import math

import numpy as np

from .. import parse
from ..backends.base import Values
from ..errors import MdgpuError, NotSupportedError
from ..styles import fix_style
from .base import Fix, group_dof, ramp_target

TFACTOR, DOF, BOLTZ, DT_OVER_TAU, MVV, FACTOR, ENERGY, ZERO_T = range(8)
USAGE = "fix ID GROUP temp/berendsen Tstart Tstop Tdamp"


def berendsen_step(s, t_target, unused):
    """LAMMPS's FixTempBerendsen::end_of_step on scalars: factor (1: nothing done), energy."""
    s[FACTOR] = 1.0
    if s[DOF] < 1.0:
        return
    t_current = s[MVV] * s[TFACTOR]
    if t_current == 0.0:
        s[ZERO_T] = 1.0
        return
    lamda = math.sqrt(1.0 + s[DT_OVER_TAU] * (t_target / t_current - 1.0))
    s[ENERGY] += t_current * (1.0 - lamda * lamda) * (0.5 * s[BOLTZ] * s[DOF])
    s[FACTOR] = lamda


def thermostat_args(style, args, usage, nextra=0):
    """(Tstart, Tstop, Tdamp) of temp/berendsen and temp/csvr, LAMMPS's checks."""
    parse.check_args(args, 3 + nextra, usage)
    if len(args) > 3 + nextra:
        raise MdgpuError(f"too many arguments (usage: {usage})")
    if args[0].startswith("v_"):
        raise NotSupportedError(f"fix {style} with a variable temperature ({args[0]}) is not supported by mdgpu")
    t0, t1, damp = (parse.finite(a, "temperature or damping time") for a in args[:3])
    if damp <= 0.0:
        raise MdgpuError(f"Fix {style} Tdamp must be > 0.0")
    return t0, t1, damp


@fix_style("temp/berendsen")
class FixTempBerendsen(Fix):
    programs = (berendsen_step,)

    def __init__(self, fix_id, group, bit, t_start, t_stop, t_period):
        super().__init__(fix_id, group, bit)
        self.t_start, self.t_stop, self.t_period = t_start, t_stop, t_period
        self.sc = Values(np.zeros(8))  # the tallied energy persists across runs

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        return cls(fix_id, group, bit, *thermostat_args("temp/berendsen", args, USAGE))

    def setup(self, sim):
        _, self.dof, tfactor = group_dof(sim, self.bit)
        s = np.array(self.sc.values(), dtype=np.float64)
        self._check(s)
        s[[TFACTOR, DOF, BOLTZ, DT_OVER_TAU, ZERO_T]] = (tfactor, self.dof, sim.units.boltz,
                                                          sim.dt / self.t_period, 0.0)
        self.sc = sim.backend.scalars(s)

    def end_of_step(self, sim):
        if self.dof < 1:
            return
        be = sim.backend
        be.group_reduce(sim.state, self.bit, "mvv", self.sc, MVV)
        be.scalar_program(berendsen_step, self.sc, ramp_target(sim, self.t_start, self.t_stop))
        if self.sc.on_host:  # on a device: reported when the scalars are next read
            self._check(self.sc.data)
        be.group_scale_v(sim.state, self.bit, self.sc, FACTOR)

    def _check(self, s):
        if s[ZERO_T] != 0.0:
            raise MdgpuError("Computed current temperature for fix temp/berendsen must not be 0.0")

    def ecouple(self):
        s = self.sc.values()
        self._check(s)
        return float(s[ENERGY])

    def compute_scalar(self, sim=None):
        """LAMMPS's f_ID: the cumulative energy removed (energy units)."""
        return self.ecouple()
