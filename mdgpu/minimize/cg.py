"""``min_style cg``: Polak-Ribiere conjugate gradients (LAMMPS's MinCG). The search direction
restarts as the force when the new direction is not downhill and every 3N iterations."""
from __future__ import annotations

from ..backends.host_min_vectors import DOT
from ._descent import DescentMin
from .base import min_style


@min_style("cg")
class MinCG(DescentMin):

    def first_direction(self):
        st = self.sim.state
        self.nlimit = 3 * st.natoms + self.nextra  # dof of the problem; LAMMPS caps it at MAXSMALLINT
        self.vec.copy("h", "f")
        self.vec.copy("g", "f")
        self.hextra = self.fextra.copy()
        self.gextra = self.fextra.copy()
        self.gg = self.fnorm_sqr()

    def next_direction(self):
        vec = self.vec
        ff, fg = vec.reduce((DOT, "f", "f"), (DOT, "f", "g"))
        fe = self.fextra
        for k in range(self.nextra):
            ff += fe[k] * fe[k]
            fg += fe[k] * self.gextra[k]
        if self.force_converged(ff):
            return True
        beta = max(0.0, (ff - fg) / self.gg)
        if (self.niter + 1) % self.nlimit == 0:
            beta = 0.0
        self.gg = ff
        vec.copy("g", "f")
        vec.lincomb("h", 1.0, "g", beta, "h")
        gh = vec.reduce((DOT, "g", "h"))[0]
        if self.nextra:
            self.gextra = self.fextra.copy()
            self.hextra = self.gextra + beta * self.hextra
            for k in range(self.nextra):
                gh += self.gextra[k] * self.hextra[k]
        if gh <= 0.0:
            vec.copy("h", "g")
            self.hextra = self.gextra.copy()
        return False
