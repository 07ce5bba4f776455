"""Energy minimisation of a Simulation as LAMMPS's ``minimize`` does it.

``minimize(sim, etol, ftol, maxiter, maxeval, settings)`` runs the min style named in
``settings.style`` (cg, sd, fire, quickmin: one module each, registered with
:func:`min_style`) and returns the :class:`~mdgpu.minimize.base.Minimizer` with its
statistics (stopping criterion, energies, force norms, iterations, evaluations).
"""
from __future__ import annotations

from .base import _STYLES, STOP_STRINGS, Minimizer, min_style  # noqa: F401
from .settings import MinSettings  # noqa: F401


def styles() -> dict[str, type]:
    """{min_style name: class}, importing the style modules once."""
    from . import cg, fire, quickmin, sd  # noqa: F401  (they register themselves)
    return _STYLES


def minimize(sim, etol, ftol, maxiter, maxeval, settings=None):
    """Minimise the potential energy of ``sim`` (positions move; the step counter advances
    by one per iteration). etol: relative energy change, ftol: force norm (force units),
    maxiter, maxeval: iteration and force-evaluation limits."""
    settings = settings or MinSettings()
    cls = styles()[settings.style]
    mz = cls(sim, settings)
    mz.run(etol, ftol, maxiter, maxeval)
    return mz
