"""What fix temp/berendsen and temp/csvr share: the arguments ``Tstart Tstop Tdamp [seed]``
with LAMMPS's checks, and the step: every step (end_of_step) the group's sum m v^2 is
reduced into a float64 scalar array on the backend, the style's scalar program forms the
velocity factor and the energy exchanged from it (on cuda: on the device), and the group's
velocities are scaled by that factor, so a step reads nothing back. The energy tallied is
the fix's ecouple and f_ID.

``fix_modify ID temp CID`` (LAMMPS's modify_param of both styles): the compute's temperature
and dof replace the group's (fix/_temp_compute.py), and a compute with a velocity bias has
it removed around the scaling (on cuda on the device for temp/com, temp/partial, temp/deform).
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
    extscalar = True  # f_ID, the energy exchanged, is extensive (thermo norm divides it), as LAMMPS's
    #: LAMMPS's fix_modify temp messages: (no such compute, not a temperature) with {id}
    temp_errors = ("Could not find fix_modify temperature compute {id}",
                   "Fix_modify temperature compute {id} does not compute temperature")

    def __init__(self, fix_id, group, bit, t_start, t_stop, t_period, scalars):
        super().__init__(fix_id, group, bit)
        self.t_start, self.t_stop, self.t_period = t_start, t_stop, t_period
        self.sc = scalars
        self.core = len(scalars.values())  # the style's own slots; a compute's scratch follows
        self.temperature = None

    def modify_temp(self, sim, cid):
        """fix_modify ID temp CID."""
        from . import _temp_compute as tc
        comp = getattr(sim, "computes", {}).get(cid)
        warning = "Group for fix_modify temp != fix group"
        if self.temp_warning_groups and comp is not None:
            warning += f": {self.group} vs {comp.group}"
        tc.modify_temp(self, sim, cid, *self.temp_errors, warning, lambda c: c.bit != self.bit)

    temp_warning_groups = True  # LAMMPS's warning names the two groups (not csvr's)

    def setup(self, sim):
        from . import _temp_compute as tc
        self.temperature = comp = tc.temperature(self, sim)
        if comp is None:
            _, self.dof, tfactor = group_dof(sim, self.bit)
        else:
            self.dof, tfactor = comp.dof, 1.0  # the compute's T goes to the sum slot as it is
        s = tc.with_scratch(self.sc.values(), self.core, comp)
        self._check(s)
        tf, dof, boltz, dt_tau = self.slots[:4]
        s[[tf, dof, boltz, dt_tau]] = (tfactor, self.dof, sim.units.boltz, sim.dt / self.t_period)
        self._clear(s)
        self.sc = sim.backend.scalars(s)

    def end_of_step(self, sim):
        if self.dof < 1:
            return
        be = sim.backend
        comp = self.temperature
        mvv, factor = self.slots[4], self.slots[5]
        if comp is None:
            be.group_reduce(sim.state, self.bit, "mvv", self.sc, mvv)
        else:
            from . import _temp_compute as tc
            tc.reduce_temperature(comp, sim, self.sc, self.core, mvv)
            if comp.dof_changes and self.sc.on_host:  # LAMMPS takes the dof with every temperature
                self.dof = comp.dof
                self.sc.data[self.slots[1]] = comp.dof
                if self.dof < 1:
                    return
        be.scalar_program(self.programs[0], self.sc, ramp_target(sim, self.t_start, self.t_stop))
        if self.sc.on_host:  # on a device: reported when the scalars are next read
            self._check(self.sc.data)
        if comp is None:
            be.group_scale_v(sim.state, self.bit, self.sc, factor)
        else:
            comp.scale_v(sim, self.bit, self.sc, factor, self.core)

    def _check(self, s):
        """The style's refusal of what its program flagged in ``s`` (none by default)."""

    def _clear(self, s):
        """Resets the style's flags in ``s`` at set-up (none by default)."""

    def ecouple(self):
        s = self.sc.values()
        self._check(s)
        return float(s[self.slots[6]])
