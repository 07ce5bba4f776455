"""What fix temp/berendsen and temp/csvr share: the arguments ``Tstart Tstop Tdamp [seed]``
with LAMMPS's checks, and the step: every step (end_of_step) the group's sum m v^2 is
reduced into a float64 scalar array on the backend, the style's scalar program forms the
velocity factor and the energy exchanged from it (on cuda: on the device), and the group's
velocities are scaled by that factor, so a step reads nothing back. The energy tallied is
the fix's ecouple and f_ID.
"""
from __future__ import annotations

import numpy as np

from .. import parse
from ..errors import MdgpuError, NotSupportedError
from .base import Fix, group_dof, ramp_target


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


class RescaleThermostat(Fix):
    """Base of the styles; ``programs[0]`` is the step's scalar program (s, T_target, unused)
    and ``slots`` the indices of (T factor, dof, boltz, dt/Tdamp, sum m v^2, velocity factor,
    energy) in the scalar array ``sc``, which persists across runs."""
    programs: tuple = ()
    slots: tuple = ()

    def __init__(self, fix_id, group, bit, t_start, t_stop, t_period, scalars):
        super().__init__(fix_id, group, bit)
        self.t_start, self.t_stop, self.t_period = t_start, t_stop, t_period
        self.sc = scalars

    def setup(self, sim):
        _, self.dof, tfactor = group_dof(sim, self.bit)
        s = np.array(self.sc.values(), dtype=np.float64)
        self._check(s)
        tf, dof, boltz, dt_tau = self.slots[:4]
        s[[tf, dof, boltz, dt_tau]] = (tfactor, self.dof, sim.units.boltz, sim.dt / self.t_period)
        self._clear(s)
        self.sc = sim.backend.scalars(s)

    def end_of_step(self, sim):
        if self.dof < 1:
            return
        be = sim.backend
        mvv, factor = self.slots[4], self.slots[5]
        be.group_reduce(sim.state, self.bit, "mvv", self.sc, mvv)
        be.scalar_program(self.programs[0], self.sc, ramp_target(sim, self.t_start, self.t_stop))
        if self.sc.on_host:  # on a device: reported when the scalars are next read
            self._check(self.sc.data)
        be.group_scale_v(sim.state, self.bit, self.sc, factor)

    def _check(self, s):
        """The style's refusal of what its program flagged in ``s`` (none by default)."""

    def _clear(self, s):
        """Resets the style's flags in ``s`` at set-up (none by default)."""

    def ecouple(self):
        s = self.sc.values()
        self._check(s)
        return float(s[self.slots[6]])
