"""``min_style sd``: steepest descent, a line search along the force at every iteration
(LAMMPS's MinSD)."""
from __future__ import annotations

from .base import ETOL, FTOL, MAXEVAL, MAXITER, min_style
from .linesearch import LineSearchMin


@min_style("sd")
class MinSD(LineSearchMin):

    def iterate(self, maxiter):
        self.h = self.sim.state.f.copy()
        self.hextra = self.fextra.copy()
        for _ in range(maxiter):
            self.next_iteration()
            self.eprevious = self.ecurrent
            fail = self.linemin(self.ecurrent)
            if fail:
                return fail
            if self.neval >= self.maxeval:
                return MAXEVAL
            if self.energy_converged():
                return ETOL
            if self.force_converged():
                return FTOL
            self.h = self.sim.state.f.copy()
            self.hextra = self.fextra.copy()
            self.output()
        return MAXITER
