"""The iteration of the line-search minimizers (LAMMPS's MinCG / MinSD iterate): a line
search along the direction h, then the evaluation, energy and force tolerances, then the next
direction, which is all a style defines."""
from __future__ import annotations

from .base import ETOL, FTOL, MAXEVAL, MAXITER
from .linesearch import LineSearchMin


class DescentMin(LineSearchMin):
    """Base of min_style cg and sd: ``first_direction`` sets h (and hextra) before the
    first iteration; ``next_direction`` checks the force tolerance (True: converged) and
    otherwise sets h for the next line search."""

    def first_direction(self):
        raise NotImplementedError

    def next_direction(self) -> bool:
        raise NotImplementedError

    def iterate(self, maxiter):
        self.first_direction()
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
            if self.next_direction():
                return FTOL
            self.output()
        return MAXITER
