"""``fix ID GROUP temp/berendsen TSTART TSTOP TDAMP``: every step (end_of_step) scale the
group's velocities by lamda = sqrt(1 + dt/Tdamp (T_target/T - 1)) (LAMMPS's Berendsen weak
coupling), T from the group's compute temp (dof = d n - d). The kinetic energy removed,
T (1 - lamda^2) dof kB / 2 per step, is tallied as ecouple, so econserve stays constant.

The factor is formed by the scalar program :func:`berendsen_step` on the backend (on cuda:
on the device) from the group's sum m v^2, so a step reads nothing back
(fix/_rescale_thermostat.py).
"""
from __future__ import annotations

import math

import numpy as np

from ..backends.base import Values
from ..errors import MdgpuError
from ..styles import fix_style
from ._rescale_thermostat import RescaleThermostat, thermostat_args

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


@fix_style("temp/berendsen")
class FixTempBerendsen(RescaleThermostat):
    programs = (berendsen_step,)
    slots = (TFACTOR, DOF, BOLTZ, DT_OVER_TAU, MVV, FACTOR, ENERGY)

    def __init__(self, fix_id, group, bit, t_start, t_stop, t_period):
        super().__init__(fix_id, group, bit, t_start, t_stop, t_period, Values(np.zeros(8)))

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        return cls(fix_id, group, bit, *thermostat_args("temp/berendsen", args, USAGE))

    def _check(self, s):
        if s[ZERO_T] != 0.0:
            raise MdgpuError("Computed current temperature for fix temp/berendsen must not be 0.0")

    def _clear(self, s):
        s[ZERO_T] = 0.0

    def compute_scalar(self, sim=None):
        """LAMMPS's f_ID: the cumulative energy removed (energy units)."""
        return self.ecouple()
