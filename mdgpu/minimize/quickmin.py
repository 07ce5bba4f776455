"""``min_style quickmin``: damped dynamics keeping only the velocity component along the
force, zeroed when it points uphill (LAMMPS's MinQuickMin); Euler steps limited by dmax.
As LAMMPS's, it does not stop at maxeval."""
from __future__ import annotations

import numpy as np

from .base import ETOL, FTOL, MAXITER, Minimizer, min_style

DELAYSTEP = 5  # iterations after a velocity reset before the energy tolerance is checked


def limited_dt(dt, v, dmax):
    """The step, shortened so that no coordinate moves more than dmax."""
    vmax = float(np.abs(v).max()) if v.size else 0.0
    return dmax / vmax if dt * vmax > dmax else dt


@min_style("quickmin")
class MinQuickMin(Minimizer):

    def init_style(self):
        self.dt = self.sim.dt
        self.last_negative = self.sim.step

    def setup_style(self):
        self.sim.state.v[:] = 0.0

    def iterate(self, maxiter):
        sim = self.sim
        ftm2v = sim.units.ftm2v
        for _ in range(maxiter):
            step = self.next_iteration()
            st = sim.state
            v, f = st.v, st.f
            vdotf = float((v * f).sum())
            if vdotf < 0.0:
                self.last_negative = step
                v[:] = 0.0
            else:
                fdotf = float((f * f).sum())
                v[:] = (vdotf / fdotf if fdotf != 0.0 else 0.0) * f
            dtv = limited_dt(self.dt, v, self.settings.dmax)
            dtfm = (dtv * ftm2v / st.per_atom_mass())[:, None]
            st.x = st.x + dtv * v
            v += dtfm * f
            self.eprevious = self.ecurrent
            self.ecurrent = self.energy_force(False)
            self.neval += 1
            if self.etol > 0.0 and step - self.last_negative > DELAYSTEP and self.energy_converged():
                return ETOL
            if self.force_converged():
                return FTOL
            self.output()
        return MAXITER
