"""``min_style fire``: the FIRE 2.0 damped dynamics of LAMMPS's MinFire (Guenole et al. 2020):
velocities mixed towards the force while v.f > 0, the step grown by dtgrow after delaystep
such iterations up to tmax * dt; on v.f <= 0 the step shrinks (not below tmin * dt), alpha
resets, positions go back half a step (halfstepback) and the velocities restart from zero.
Integrators eulerimplicit (default), verlet, leapfrog, eulerexplicit; no step moves a
coordinate more than dmax. As LAMMPS's, it does not stop at maxeval."""
from __future__ import annotations

import math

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

    def _dtfm(self, dt):
        st = self.sim.state
        return (dt * self.sim.units.ftm2v / st.per_atom_mass())[:, None]

    def iterate(self, maxiter):
        sim, s = self.sim, self.settings
        integrator = s.integrator
        if integrator == "leapfrog":
            self.energy_force(False)
            self.neval += 1
            st = sim.state
            st.v[:] = self._dtfm(-0.5 * self.dt) * st.f
        for _ in range(maxiter):
            step = self.next_iteration()
            st = sim.state
            v, f = st.v, st.f
            vdotf = float((v * f).sum())
            if vdotf > 0.0:
                vdotv = float((v * v).sum())
                fdotf = float((f * f).sum())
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
                    st.x = st.x - 0.5 * self.dt * v
                v[:] = 0.0
                self.flagv0 = True
            if self.flagv0:
                # velocities from one force step, only to limit the first move by dmax
                self.energy_force(False)
                self.neval += 1
                st = sim.state
                st.v[:] = self._dtfm(self.dt) * st.f
            st = sim.state
            dtv = limited_dt(self.dt, st.v, s.dmax)
            if self.flagv0:
                st.v[:] = 0.0
            mix = vdotf > 0.0
            v, f = st.v, st.f
            if integrator in ("eulerimplicit", "leapfrog"):
                v += self._dtfm(dtv) * f
                if mix:
                    v[:] = scale1 * v + scale2 * f
                st.x = st.x + dtv * v
                self.eprevious = self.ecurrent
                self.ecurrent = self.energy_force(False)
                self.neval += 1
            elif integrator == "verlet":
                dtfm = self._dtfm(0.5 * dtv)
                v += dtfm * f
                if mix:
                    v[:] = scale1 * v + scale2 * f
                st.x = st.x + dtv * v
                self.eprevious = self.ecurrent
                self.ecurrent = self.energy_force(False)
                self.neval += 1
                st = sim.state
                st.v += self._dtfm(0.5 * dtv) * st.f
            else:  # eulerexplicit
                dtfm = self._dtfm(dtv)
                if mix:
                    v[:] = scale1 * v + scale2 * f
                st.x = st.x + dtv * v
                v += dtfm * f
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
