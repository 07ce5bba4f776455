"""Thermodynamic quantities as LAMMPS's ``compute temp`` and ``compute pressure`` define them,
in the simulation's unit style (``units``: an :class:`mdgpu.units.Units`, default lj where
kB = mvv2e = nktv2p = 1)."""
from __future__ import annotations

import numpy as np

from .groupmath import group_temperature  # noqa: F401  (the one group temperature; dof per dimension)
from .state import State
from .units import LJ, Units


def temperature_dof(state: State, count: int | None = None) -> int:
    """Degrees of freedom of group all: dim N minus the dim of the centre of mass (dim = 2 or 3,
    ``state.box.dimension``). ``count``: the atom count the dof was fixed with (LAMMPS fixes
    it when a run is set up); default the atoms now."""
    dim = state.box.dimension
    n = state.natoms if count is None else count
    return dim * n - dim


def kinetic_sum(state: State, sel=None) -> float:
    """sum m v^2 (twice the kinetic energy, mass * velocity^2 units) of the selected atoms."""
    m = state.per_atom_mass()
    v = state.v
    if sel is not None:
        m, v = m[sel], v[sel]
    return float((m * (v * v).sum(axis=1)).sum())


def temperature_from_mv2(mv2: float, dof: int, units: Units = LJ) -> float:
    """T = mvv2e sum m v^2 / (dof kB), temperature units."""
    # LAMMPS multiplies by its tfactor = mvv2e / (dof boltz) rather than dividing.
    return mv2 * (units.mvv2e / (dof * units.boltz)) if dof > 0 else 0.0


def temperature(state: State, units: Units = LJ, count: int | None = None) -> float:
    return temperature_from_mv2(kinetic_sum(state), temperature_dof(state, count), units)


def kinetic_energy(temp: float, dof: int, units: Units = LJ) -> float:
    """KE = T dof kB / 2 (energy units), in LAMMPS's operation order."""
    return temp * (0.5 * dof * units.boltz)


def pressure(temp: float, dof: int, virial_diag_sum: float, volume: float, ptail: float = 0.0,
             units: Units = LJ, dimension: int = 3) -> float:
    """Scalar pressure (pressure units) from T, dof and the trace of the pair virial
    W = sum r_ij f_ij (energy units) over the ``dimension`` diagonal components; ``volume``
    is the area in 2-D (compute pressure)."""
    inv_v = 1.0 / volume
    return (dof * units.boltz * temp + virial_diag_sum + dimension * ptail * inv_v) / dimension * inv_v * units.nktv2p
