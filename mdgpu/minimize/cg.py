"""``min_style cg``: Polak-Ribiere conjugate gradients (LAMMPS's MinCG). The search direction
restarts as the force when the new direction is not downhill and every 3N iterations."""
from __future__ import annotations

from .base import FTOL, MAXEVAL, MAXITER, ETOL, min_style
from .linesearch import LineSearchMin


@min_style("cg")
class MinCG(LineSearchMin):

    def iterate(self, maxiter):
        st = self.sim.state
        nlimit = 3 * st.natoms + self.nextra  # dof of the problem; LAMMPS caps it at MAXSMALLINT
        self.h = st.f.copy()
        self.g = st.f.copy()
        self.hextra = self.fextra.copy()
        self.gextra = self.fextra.copy()
        gg = self.fnorm_sqr()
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
            f = self.sim.state.f
            ff = float((f * f).sum())
            fg = float((f * self.g).sum())
            fe = self.fextra
            for k in range(self.nextra):
                ff += fe[k] * fe[k]
                fg += fe[k] * self.gextra[k]
            if self.force_converged(ff):
                return FTOL
            beta = max(0.0, (ff - fg) / gg)
            if (self.niter + 1) % nlimit == 0:
                beta = 0.0
            gg = ff
            self.g = f.copy()
            self.h = self.g + beta * self.h
            gh = float((self.g * self.h).sum())
            if self.nextra:
                self.gextra = self.fextra.copy()
                self.hextra = self.gextra + beta * self.hextra
                for k in range(self.nextra):
                    gh += self.gextra[k] * self.hextra[k]
            if gh <= 0.0:
                self.h = self.g.copy()
                self.hextra = self.gextra.copy()
            self.output()
        return MAXITER
