"""``fix ID GROUP nvt temp TSTART TSTOP TDAMP [tchain N] [tloop N] [drag D] [mtk yes|no]``:
Nose-Hoover chain thermostat with velocity Verlet (LAMMPS's fix nvt: chain of 3, one loop,
no drag by default). The chain advances a half step before the first and after the second
Verlet half step, each time scaling the group's velocities.

The chain lives in a float64 scalar array on the backend (layout below) and is advanced by
the scalar program :func:`nvt_half_step`, so on cuda a step moves nothing between host and
device: the group's sum m v^2 is reduced into the array, the program updates the chain and
leaves the velocity factor, and the scale kernel reads it there. A backend that offers
``scaled_initial_integrate`` / ``final_integrate_program`` (cuda) runs the first scale inside
the first Verlet pass and the sum inside the second, the program in the sum's last pass:
program, scaled nve, forces, nve + block sums, sum + program, scale (6 launches).
"""
from __future__ import annotations

import numpy as np

from .. import parse
from ..backends.base import Values
from ..errors import MdgpuError, NotSupportedError
from ..styles import fix_style
from . import _temp_compute as tc
from ._nhchain import CHAIN_CALLS, chain_forces, chain_masses, temp_chain
from .base import Fix, group_dof, half_dtf, ramp_target

# Scalar layout: constants written at set-up, then the per-step values, then the chain.
(M, NC, DTHALF, DT4, DT8, TDRAG, TFREQ, TDOF, TFACTOR, BOLTZ,
 TCUR, TTARGET, KETARGET, FACTOR, MVV) = range(15)
CHAIN = 16  # eta[M], eta_dot[M + 1] (the extra element stays 0), eta_dotdot[M], eta_mass[M]
# then, with fix_modify temp, the temperature compute's scratch slots (see _temp_compute)


def nvt_setup(s, t_target, unused):
    """LAMMPS's FixNH::setup for the thermostat: current temperature, target, masses and the
    upper chain accelerations."""
    m = int(s[M])
    ed, edd, em = CHAIN + m, CHAIN + 2 * m + 1, CHAIN + 3 * m + 1
    s[TCUR] = s[MVV] * s[TFACTOR]
    s[TTARGET] = t_target
    s[KETARGET] = s[TDOF] * s[BOLTZ] * t_target
    f2 = s[TFREQ] * s[TFREQ]
    chain_masses(s, em, m, s[TDOF] * s[BOLTZ] * t_target / f2, s[BOLTZ] * t_target, f2)
    chain_forces(s, ed, edd, em, m, s[BOLTZ] * t_target)


def nvt_half_step(s, t_target, final):
    """One chain half step (LAMMPS's nhc_temp_integrate, _nhchain.temp_chain); ``final`` = 1
    after the second Verlet half, where the temperature is the freshly reduced one. Leaves
    the velocity factor of the step in s[FACTOR] (the product over the tloop sub-steps)."""
    if final > 0.5:
        s[TCUR] = s[MVV] * s[TFACTOR]
    s[TTARGET] = t_target
    ke_target = s[TDOF] * s[BOLTZ] * t_target
    s[KETARGET] = ke_target
    s[TCUR], s[FACTOR] = temp_chain(s, CHAIN, int(s[M]), int(s[NC]), s[TDOF], s[BOLTZ], t_target, ke_target,
                                    s[TFREQ], s[TCUR], s[DTHALF], s[DT4], s[DT8], s[TDRAG])


nvt_setup.device_calls = CHAIN_CALLS
nvt_half_step.device_calls = CHAIN_CALLS


@fix_style("nvt")
class FixNVT(Fix):
    time_integrate = True
    # LAMMPS writes the chain to restart files and restores it into a fix nvt re-specified
    # with the same ID after read_restart (mdgpu.restart).
    restart_global = True
    # f_ID in thermo: the energy the thermostat exchanged (LAMMPS's compute_scalar, extensive)
    extscalar = True
    # f_ID reads the chain's scalar array, not the atoms (a cuda thermo row copies no state)
    reads_host_state = False
    programs = (nvt_setup, nvt_half_step)

    def __init__(self, fix_id, group, bit, t_start, t_stop, t_period, tchain=3, tloop=1, drag=0.0):
        super().__init__(fix_id, group, bit)
        if t_start <= 0.0 or t_stop <= 0.0:
            raise MdgpuError("target temperatures must be positive")
        if t_period <= 0.0:
            raise MdgpuError("Tdamp must be positive")
        if tchain < 1 or tloop < 1:
            raise MdgpuError("tchain and tloop must be at least 1")
        self.t_start, self.t_stop, self.t_period = t_start, t_stop, t_period
        self.t_freq = 1.0 / t_period
        self.mtchain, self.nc_tchain, self.drag = tchain, tloop, drag
        # Host values until the first set-up puts them on the backend (eta, eta_dot persist
        # across runs, as in LAMMPS).
        self.sc = Values(np.zeros(CHAIN + 4 * tchain + 1))

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        usage = "fix ID GROUP nvt temp TSTART TSTOP TDAMP [tchain N] [tloop N] [drag D]"
        parse.check_args(args, 4, usage)
        if args[0] != "temp":
            if args[0] in ("iso", "aniso", "tri", "x", "y", "z", "couple"):
                raise NotSupportedError(f"fix nvt keyword {args[0]} is not supported by mdgpu (barostats)")
            raise MdgpuError(f"fix nvt needs the temp keyword first (usage: {usage})")
        t0, t1, damp = (parse.finite(a, "temperature or damping time") for a in args[1:4])
        kw = parse.keywords(args[4:], {"tchain": 1, "tloop": 1, "drag": 1, "mtk": 1, "ptemp": 1, "dilate": 1,
                                       "fixedpoint": 3, "update": 1, "disc": 0}, usage)
        for key in ("ptemp", "dilate", "fixedpoint", "update", "disc"):
            if key in kw:
                raise NotSupportedError(f"fix nvt keyword {key} is not supported by mdgpu")
        tchain = parse.integer(kw["tchain"][0], "tchain") if "tchain" in kw else 3
        tloop = parse.integer(kw["tloop"][0], "tloop") if "tloop" in kw else 1
        drag = parse.finite(kw["drag"][0], "drag") if "drag" in kw else 0.0
        if "mtk" in kw:
            parse.yesno(kw["mtk"][0], "mtk")
        if drag < 0.0:
            raise MdgpuError("drag must not be negative")
        return cls(fix_id, group, bit, t0, t1, damp, tchain=tchain, tloop=tloop, drag=drag)

    def modify_temp(self, sim, cid):
        """fix_modify ID temp CID (LAMMPS's FixNH::modify_param)."""
        tc.modify_temp(self, sim, cid, "Could not find fix_modify temperature ID {id}",
                       "Fix_modify temperature ID {id} does not compute temperature",
                       "Temperature for fix modify is not for group all", lambda c: c.group != "all")

    def setup(self, sim):
        self.temperature = comp = tc.temperature(self, sim)
        if comp is None:
            _, tdof, tfactor = group_dof(sim, self.bit)
        else:
            # the compute's T goes to MVV as it is (TFACTOR 1), its dof to TDOF
            tdof, tfactor = comp.dof, 1.0
        if tdof <= 0:
            raise MdgpuError(f"fix {self.id} nvt: group {self.group} has no degrees of freedom")
        dt, u = sim.dt, sim.units
        self.base = core = CHAIN + 4 * self.mtchain + 1
        s = tc.with_scratch(self.sc.values(), core, comp)
        s[[M, NC, DTHALF, DT4, DT8, TDRAG, TFREQ, TDOF, TFACTOR, BOLTZ]] = (
            self.mtchain, self.nc_tchain, 0.5 * dt, 0.25 * dt, 0.125 * dt,
            1.0 - (dt * self.t_freq * self.drag / self.nc_tchain), self.t_freq, tdof, tfactor, u.boltz)
        be = sim.backend
        self.sc = be.scalars(s)
        self._reduce(sim)
        be.scalar_program(nvt_setup, self.sc, ramp_target(sim, self.t_start, self.t_stop))

    def _reduce(self, sim):
        comp = self.temperature
        if comp is None:
            sim.backend.group_reduce(sim.state, self.bit, "mvv", self.sc, MVV)
            return
        tc.reduce_temperature(comp, sim, self.sc, self.base, MVV)
        if comp.dof_changes and self.sc.on_host:  # LAMMPS takes the dof with every temperature
            self.sc.data[TDOF] = comp.dof

    def _scale(self, sim):
        if self.temperature is None:
            sim.backend.group_scale_v(sim.state, self.bit, self.sc, FACTOR)
        else:
            self.temperature.scale_v(sim, self.bit, self.sc, FACTOR, self.base)

    def _folded(self, be):
        """Whether the backend folds this step's scale and m v.v sum into its integrate passes
        (cuda: 6 launches a step instead of 9): the group's own temperature only, and the
        plain velocity scale (nvt/sllod has its own)."""
        return (getattr(self, "temperature", None) is None and hasattr(be, "scaled_initial_integrate")
                and type(self)._scale is FixNVT._scale)

    def initial_integrate(self, sim):
        be = sim.backend
        be.scalar_program(nvt_half_step, self.sc, ramp_target(sim, self.t_start, self.t_stop), 0.0)
        if self._folded(be):
            be.scaled_initial_integrate(sim.state, sim.dt, half_dtf(sim), self.bit, self.sc, FACTOR)
            return
        self._scale(sim)
        be.initial_integrate(sim.state, sim.dt, half_dtf(sim), self.bit)

    def final_integrate(self, sim):
        be = sim.backend
        target = ramp_target(sim, self.t_start, self.t_stop)
        if self._folded(be):
            be.final_integrate_program(sim.state, half_dtf(sim), self.bit, self.sc, MVV, nvt_half_step, target, 1.0)
        else:
            be.final_integrate(sim.state, half_dtf(sim), self.bit)
            self._reduce(sim)
            be.scalar_program(nvt_half_step, self.sc, target, 1.0)
        self._scale(sim)

    def segment_ops(self, sim):
        """Its compiled path in a cpu run segment (mdgpu/backends/cpu/segments.py): the same
        primitives in the same order as initial_integrate / final_integrate; None with a
        temperature compute (fix_modify temp), whose reduction has no compiled path."""
        if getattr(self, "temperature", None) is not None:
            return None
        t, b = (nvt_half_step, self.sc, self.t_start, self.t_stop), self.bit
        return [("initial_integrate", "scalar_program", b, t + (0.0,)),
                ("initial_integrate", "scale_v", b, (self.sc, FACTOR)),
                ("initial_integrate", "nve_initial", b, ()),
                ("final_integrate", "nve_final", b, ()),
                ("final_integrate", "reduce_mvv", b, (self.sc, MVV)),
                ("final_integrate", "scalar_program", b, t + (1.0,)),
                ("final_integrate", "scale_v", b, (self.sc, FACTOR))]

    def compute_scalar(self, sim):
        return self.ecouple()

    def ecouple(self):
        s = self.sc.values()
        m = self.mtchain
        e, ed, em = CHAIN, CHAIN + m, CHAIN + 3 * m + 1
        kt = s[BOLTZ] * s[TTARGET]
        energy = s[KETARGET] * s[e] + 0.5 * s[em] * s[ed] * s[ed]
        for k in range(1, m):
            energy += kt * s[e + k] + 0.5 * s[em + k] * s[ed + k] * s[ed + k]
        return float(energy)
