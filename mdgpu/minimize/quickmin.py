"""``min_style quickmin``: damped dynamics keeping only the velocity component along the
force, zeroed when it points uphill (LAMMPS's MinQuickMin); Euler steps limited by dmax.
As LAMMPS's, it does not stop at maxeval."""
from __future__ import annotations

from ..backends.host_min_vectors import ABSMAX, DOT
from .base import ETOL, FTOL, MAXITER, Minimizer, min_style

DELAYSTEP = 5  # iterations after a velocity reset before the energy tolerance is checked


def limited_dt(dt, vec, dmax):
    """The step, shortened so that no coordinate moves more than dmax (``vec``: the
    minimisation's vectors, whose v is read)."""
    vmax = vec.reduce((ABSMAX, "v", None))[0]
    return dmax / vmax if dt * vmax > dmax else dt


@min_style("quickmin")
class MinQuickMin(Minimizer):

    def init_style(self):
        self.dt = self.sim.dt
        self.last_negative = self.sim.step

    def setup_style(self):
        self.sim.state.v[:] = 0.0

    def iterate(self, maxiter):
        sim, vec = self.sim, self.vec
        for _ in range(maxiter):
            step = self.next_iteration()
            vdotf, fdotf = vec.reduce((DOT, "v", "f"), (DOT, "f", "f"))
            if vdotf < 0.0:
                self.last_negative = step
                vec.zero("v")
            else:
                vec.lincomb("v", 0.0, "v", vdotf / fdotf if fdotf != 0.0 else 0.0, "f")
            dtv = limited_dt(self.dt, vec, self.settings.dmax)
            vec.lincomb("x", 1.0, "x", dtv, "v")
            vec.force_step(dtv, True)
            self.eprevious = self.ecurrent
            self.ecurrent = self.energy_force(False)
            self.neval += 1
            if self.etol > 0.0 and step - self.last_negative > DELAYSTEP and self.energy_converged():
                return ETOL
            if self.force_converged():
                return FTOL
            self.output()
        return MAXITER
