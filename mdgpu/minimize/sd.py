"""``min_style sd``: steepest descent, a line search along the force at every iteration
(LAMMPS's MinSD)."""
from __future__ import annotations

from ._descent import DescentMin
from .base import min_style


@min_style("sd")
class MinSD(DescentMin):

    def first_direction(self):
        self.vec.copy("h", "f")
        self.hextra = self.fextra.copy()

    def next_direction(self):
        if self.force_converged():
            return True
        self.first_direction()
        return False
