"""``fix ID GROUP temp/rescale N TSTART TSTOP WINDOW FRACTION``: every N steps, if
|T - target| > window, move T a fraction of the way to the target by scaling velocities.

The decision and the factor are made by the scalar program :func:`rescale_decide` on the
backend (on cuda: on the device), and the group scale reads the factor there (1 when no
rescale is due), so the host learns nothing per step; the tallied energy is read back by
``ecouple`` on output steps.
"""
from __future__ import annotations

import math

import numpy as np

from .. import parse
from ..backends.base import Values
from ..errors import MdgpuError
from ..styles import fix_style
from . import _temp_compute as tc
from .base import Fix, group_dof, ramp_target

TFACTOR, EFACTOR, WINDOW, FRACTION, MVV, FACTOR, ENERGY, ZERO_T, TCUR = range(9)


def rescale_decide(s, t_target, unused):
    """LAMMPS's FixTempRescale::end_of_step on scalars: factor (1: no rescale) and energy."""
    t_current = s[MVV] * s[TFACTOR]
    s[TCUR] = t_current
    s[FACTOR] = 1.0
    if t_current == 0.0:
        s[ZERO_T] = 1.0
        return
    if abs(t_current - t_target) > s[WINDOW]:
        t_new = t_current - s[FRACTION] * (t_current - t_target)
        s[FACTOR] = math.sqrt(t_new / t_current)
        s[ENERGY] += (t_current - t_new) * s[EFACTOR]


@fix_style("temp/rescale")
class FixTempRescale(Fix):
    # f_ID in thermo: the energy the thermostat exchanged (LAMMPS's compute_scalar, extensive)
    extscalar = True
    programs = (rescale_decide,)

    def __init__(self, fix_id, group, bit, nevery, t_start, t_stop, window, fraction):
        super().__init__(fix_id, group, bit)
        if nevery <= 0:
            raise MdgpuError("N must be a positive integer")
        self.nevery, self.t_start, self.t_stop = nevery, t_start, t_stop
        self.window, self.fraction = window, fraction
        self.sc = Values(np.zeros(9))  # the energy persists across runs

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        usage = "fix ID GROUP temp/rescale N TSTART TSTOP WINDOW FRACTION"
        parse.check_args(args, 5, usage)
        if len(args) > 5:
            raise MdgpuError(f"too many arguments (usage: {usage})")
        n = parse.integer(args[0], "N")
        t0, t1, window, fraction = (parse.finite(a, "temp/rescale parameter") for a in args[1:5])
        if not 0.0 <= fraction <= 1.0:
            raise MdgpuError(f"fraction must be between 0 and 1, got {args[4]}")
        return cls(fix_id, group, bit, n, t0, t1, window, fraction)

    def modify_temp(self, sim, cid):
        """fix_modify ID temp CID (LAMMPS's FixTempRescale::modify_param)."""
        tc.modify_temp(self, sim, cid, "Could not find fix_modify temperature compute {id}",
                       "Fix_modify temperature compute {id} does not compute temperature",
                       "Group for fix_modify temp != fix group", lambda c: c.bit != self.bit)

    def setup(self, sim):
        self.temperature = comp = tc.temperature(self, sim)
        if comp is None:
            _, self.dof, tfactor = group_dof(sim, self.bit)
        else:
            self.dof, tfactor = comp.dof, 1.0  # the compute's T goes to MVV as it is
        s = tc.with_scratch(self.sc.values(), 9, comp)
        self._check(s)
        s[[TFACTOR, EFACTOR, WINDOW, FRACTION, ZERO_T]] = (tfactor, 0.5 * sim.units.boltz * self.dof,
                                                           self.window, self.fraction, 0.0)
        self.sc = sim.backend.scalars(s)

    def end_of_step(self, sim):
        if self.dof < 1:
            return
        be = sim.backend
        comp = self.temperature
        if comp is None:
            be.group_reduce(sim.state, self.bit, "mvv", self.sc, MVV)
        else:
            tc.reduce_temperature(comp, sim, self.sc, 9, MVV)
            if comp.dof_changes and self.sc.on_host:  # LAMMPS takes the dof with every temperature
                self.dof = comp.dof
                self.sc.data[EFACTOR] = 0.5 * sim.units.boltz * comp.dof
        be.scalar_program(rescale_decide, self.sc, ramp_target(sim, self.t_start, self.t_stop))
        # A zero temperature stops the run at once where the scalars are on the host; on a
        # device it is reported when the scalars are next read (ecouple, next set-up).
        if self.sc.on_host:
            self._check(self.sc.data)
        if comp is None:
            be.group_scale_v(sim.state, self.bit, self.sc, FACTOR)
        else:
            comp.scale_v(sim, self.bit, self.sc, FACTOR, 9)

    def _check(self, s):
        if s[ZERO_T] != 0.0:
            raise MdgpuError(f"fix {self.id} temp/rescale: cannot rescale a temperature of 0")

    def compute_scalar(self, sim):
        return self.ecouple()

    def ecouple(self):
        s = self.sc.values()
        self._check(s)
        return float(s[ENERGY])
