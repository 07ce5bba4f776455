"""``min_style fire``: the FIRE 2.0 damped dynamics of LAMMPS's MinFire (Guenole et al. 2020):
velocities mixed towards the force while v.f > 0, the step grown by dtgrow after delaystep
such iterations up to tmax * dt; on v.f <= 0 the step shrinks (not below tmin * dt), alpha
resets, positions go back half a step (halfstepback) and the velocities restart from zero.
Integrators eulerimplicit (default), verlet, leapfrog, eulerexplicit; no step moves a
coordinate more than dmax. As LAMMPS's, it does not stop at maxeval."""
from __future__ import annotations

import math

from ..backends.host_min_vectors import DOT
from ..errors import NotSupportedError
from .base import ETOL, FTOL, MAXITER, MAXVDOTF, Minimizer, min_style
from .quickmin import limited_dt


@min_style("fire")
class MinFire(Minimizer):

    def init_style(self):
        s = self.settings
        if s.abcfire:
            raise NotSupportedError("min_modify abcfire yes is not supported by mdgpu")
        self.dt = self.sim.dt
        self.dtmax, self.dtmin = s.tmax * self.dt, s.tmin * self.dt
        self.alpha = s.alpha0
        self.last_negative = self.step_start = self.sim.step
        self.vdotf_negative = 0

    def setup_style(self):
        self.sim.state.v[:] = 0.0
        self.flagv0 = True

    def iterate(self, maxiter):
        sim, s, vec = self.sim, self.settings, self.vec
        integrator = s.integrator
        if integrator == "leapfrog":
            self.energy_force(False)
            self.neval += 1
            vec.force_step(-0.5 * self.dt, False)
        for _ in range(maxiter):
            step = self.next_iteration()
            vdotf, vdotv, fdotf = vec.reduce((DOT, "v", "f"), (DOT, "v", "v"), (DOT, "f", "f"))
            if vdotf > 0.0:
                self.vdotf_negative = 0
                scale1 = 1.0 - self.alpha
                scale2 = 0.0 if fdotf <= 1e-20 else self.alpha * math.sqrt(vdotv / fdotf)
                if step - self.last_negative > s.delaystep:
                    self.dt = min(self.dt * s.dtgrow, self.dtmax)
                    sim.dt = self.dt
                    self.alpha *= s.alphashrink
            else:
                self.last_negative = step
                if not (step - self.step_start < s.delaystep and s.initialdelay):
                    self.alpha = s.alpha0
                    if self.dt * s.dtshrink >= self.dtmin:
                        self.dt *= s.dtshrink
                        sim.dt = self.dt
                self.vdotf_negative += 1
                if s.vdfmax > 0 and self.vdotf_negative > s.vdfmax:
                    return MAXVDOTF
                if s.halfstepback:
                    vec.lincomb("x", 1.0, "x", -0.5 * self.dt, "v")
                vec.zero("v")
                self.flagv0 = True
            if self.flagv0:
                # velocities from one force step, only to limit the first move by dmax
                self.energy_force(False)
                self.neval += 1
                vec.force_step(self.dt, False)
            dtv = limited_dt(self.dt, vec, s.dmax)
            if self.flagv0:
                vec.zero("v")
            mix = vdotf > 0.0
            if integrator in ("eulerimplicit", "leapfrog"):
                vec.force_step(dtv, True)
                if mix:
                    vec.lincomb("v", scale1, "v", scale2, "f")
                vec.lincomb("x", 1.0, "x", dtv, "v")
                self.eprevious = self.ecurrent
                self.ecurrent = self.energy_force(False)
                self.neval += 1
            elif integrator == "verlet":
                vec.force_step(0.5 * dtv, True)
                if mix:
                    vec.lincomb("v", scale1, "v", scale2, "f")
                vec.lincomb("x", 1.0, "x", dtv, "v")
                self.eprevious = self.ecurrent
                self.ecurrent = self.energy_force(False)
                self.neval += 1
                vec.force_step(0.5 * dtv, True)
            else:  # eulerexplicit
                if mix:
                    vec.lincomb("v", scale1, "v", scale2, "f")
                vec.lincomb("x", 1.0, "x", dtv, "v")
                vec.force_step(dtv, True)
                self.eprevious = self.ecurrent
                self.ecurrent = self.energy_force(False)
                self.neval += 1
            self.flagv0 = False
            if self.etol > 0.0 and step - self.last_negative > s.delaystep and self.energy_converged():
                return ETOL
            if self.force_converged():
                return FTOL
            self.output()
        return MAXITER
