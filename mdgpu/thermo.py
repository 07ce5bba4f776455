"""Thermodynamic quantities as LAMMPS's ``compute temp`` and ``compute pressure`` define them
(lj units: kB = 1, mvv2e = 1, nktv2p = 1)."""
from __future__ import annotations

import numpy as np

from .state import State


def temperature_dof(state: State, count: int | None = None) -> int:
    """Degrees of freedom of group all: dim N minus the dim of the centre of mass (dim = 2 or 3,
    ``state.box.dimension``). ``count``: the atom count the dof was fixed with (LAMMPS fixes
    it when a run is set up); default the atoms now."""
    dim = state.box.dimension
    n = state.natoms if count is None else count
    return dim * n - dim


def group_temperature(state: State, sel) -> tuple[float, int]:
    """(T, dof) of the atoms in boolean mask ``sel``, dof = dim n - dim (compute temp)."""
    dim = state.box.dimension
    n = int(np.count_nonzero(sel))
    dof = dim * n - dim
    if dof <= 0:
        return 0.0, dof
    m = state.per_atom_mass()[sel]
    v = state.v[sel]
    return temperature_from_mv2(float((m * (v * v).sum(axis=1)).sum()), dof), dof


def kinetic_sum(state: State) -> float:
    """sum m v^2 (twice the kinetic energy)."""
    m = state.per_atom_mass()
    return float((m * (state.v * state.v).sum(axis=1)).sum())


def temperature_from_mv2(mv2: float, dof: int) -> float:
    # LAMMPS multiplies by the factor 1/dof rather than dividing.
    return mv2 * (1.0 / dof) if dof > 0 else 0.0


def temperature(state: State, count: int | None = None) -> float:
    return temperature_from_mv2(kinetic_sum(state), temperature_dof(state, count))


def pressure(temp: float, dof: int, virial_diag_sum: float, volume: float, ptail: float = 0.0,
             dimension: int = 3) -> float:
    """Scalar pressure from T, dof and the trace of the pair virial W = sum r_ij f_ij over the
    ``dimension`` diagonal components; ``volume`` is the area in 2-D (compute pressure)."""
    inv_v = 1.0 / volume
    return (dof * temp + virial_diag_sum + dimension * ptail * inv_v) / dimension * inv_v
