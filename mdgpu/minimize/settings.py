"""``min_style`` and ``min_modify`` settings of a minimisation, with LAMMPS's defaults."""
from __future__ import annotations

from dataclasses import dataclass

LINES = ("backtrack", "quadratic", "forcezero")
NORMS = ("two", "max", "inf")
INTEGRATORS = ("eulerimplicit", "verlet", "leapfrog", "eulerexplicit")


@dataclass
class MinSettings:
    """style: cg | sd | fire | quickmin. dmax: largest move of one coordinate per line search
    or damped-dynamics step (distance units). line: the line search of cg and sd. norm: the
    force norm ftol is compared with (two: 2-norm of all 3N components, max: largest per-atom
    force magnitude, inf: largest component). The rest are fire's (times in units of the
    timestep: tmax, tmin; steps: delaystep, vdfmax)."""

    style: str = "cg"
    dmax: float = 0.1
    line: str = "quadratic"
    norm: str = "two"
    integrator: str = "eulerimplicit"
    tmax: float = 10.0
    tmin: float = 0.02
    delaystep: int = 20
    dtgrow: float = 1.1
    dtshrink: float = 0.5
    alpha0: float = 0.25
    alphashrink: float = 0.99
    halfstepback: bool = True
    initialdelay: bool = True
    vdfmax: int = 2000
    abcfire: bool = False
