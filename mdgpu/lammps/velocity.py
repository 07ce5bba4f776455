"""``velocity GROUP create|set|scale|ramp|zero``: LAMMPS's velocity commands, reproduced.

``create``: raw triples come from RanPark (per atom id for ``loop all``, storage order for
``loop local``, per coordinate for ``loop geom``), are scaled by 1/sqrt(m), optionally
stripped of linear and angular momentum, then rescaled to temperature T with the group's
dof = dim N - dim (2-D: vz set to 0), with the unit style's kB and mvv2e (velocities in distance/time units).
"""
from __future__ import annotations

import numpy as np

from ..errors import MdgpuError
from .. import groupmath
from ..state import State
from ..thermo import group_temperature
from ..units import LJ
from . import random_park


def _sel(state, sel):
    return np.ones(state.natoms, dtype=bool) if sel is None else sel


def zero_momentum(state: State, sel=None, dims=None) -> None:
    """Subtract the centre-of-mass velocity of the selected atoms (components in ``dims``)."""
    groupmath.zero_momentum(state, _sel(state, sel), dims)


def zero_rotation(state: State, sel=None) -> None:
    """Subtract the rigid rotation omega x (x - xcm) that carries the angular momentum."""
    groupmath.zero_rotation(state, _sel(state, sel))


def scale_to(state, sel, t_target, what="velocity", units=LJ):
    """Rescale the selected velocities to temperature ``t_target`` (temperature units)."""
    t, dof = group_temperature(state, sel, units)
    if dof <= 0:
        raise MdgpuError(f"cannot set a temperature with {int(sel.sum())} atom(s): no degrees of freedom "
                         "left after removing the centre-of-mass motion")
    if t == 0.0:
        raise MdgpuError(f"cannot scale velocities to a temperature: the {what} velocities are all zero")
    state.v[sel] *= np.sqrt(t_target / t)


def velocity_create(state: State, t_target: float, seed: int, dist: str = "uniform",
                    loop: str = "all", mom: bool = True, rot: bool = False, sel=None,
                    storage_order=None, units=LJ) -> None:
    """Assign random velocities at temperature ``t_target`` (temperature units) to the selected atoms.

    ``storage_order``: storage indices in LAMMPS's storage order (``loop local`` walks it);
    default: the order atoms are stored in ``state``."""
    if seed <= 0:
        raise MdgpuError(f"seed must be a positive integer, got {seed}")
    if t_target < 0.0:
        raise MdgpuError(f"temperature must not be negative, got {t_target}")
    n = state.natoms
    if n == 0:
        return
    sel = _sel(state, sel)
    gauss = dist == "gaussian"
    if loop == "all":
        # One stream over ids 1..max id; atom with id k takes the k-th triple.
        nid = int(state.ids.max())
        triples = random_park.random_triples_sequence(nid, seed, gauss, 0)
        raw = triples[state.ids - 1]
    elif loop == "local":
        # The stream advances only for group members, in (LAMMPS's) storage order.
        order = np.arange(n) if storage_order is None else storage_order
        idx = order[sel[order]]
        raw = np.zeros((n, 3))
        raw[idx] = random_park.random_triples_sequence(len(idx), seed, gauss, random_park.WARMUP)
    else:
        raw = random_park.random_triples_geom(state.x, seed, gauss)
    factor = (1.0 / np.sqrt(state.per_atom_mass()))[:, None]
    state.v[sel] = (raw * factor)[sel]
    if state.box.dimension == 2:
        state.v[sel, 2] = 0.0  # the z numbers were drawn all the same, as LAMMPS
    if mom:
        zero_momentum(state, sel)
    if rot:
        zero_rotation(state, sel)
    scale_to(state, sel, t_target, what="random", units=units)


def velocity_set(state, sel, values, scale, sum_=False):
    """values: 3 entries, None for NULL (component unchanged); ``scale``: lattice spacing or 1."""
    if state.box.dimension == 2 and values[2] is not None and values[2] != 0.0:
        raise MdgpuError("Cannot set non-zero z velocity for 2d simulation")
    for d, val in enumerate(values):
        if val is None:
            continue
        if sum_:
            state.v[sel, d] += val * scale[d]
        else:
            state.v[sel, d] = val * scale[d]


def velocity_ramp(state, sel, vdim, vlo, vhi, cdim, clo, chi, sum_=False):
    """v[vdim] = vlo + f (vhi - vlo) with f = (x[cdim] - clo) / (chi - clo) clamped to [0, 1]."""
    if state.box.dimension == 2 and vdim == 2:
        raise MdgpuError("Velocity ramp in z for a 2d problem")
    frac = (state.x[sel, cdim] - clo) / (chi - clo)
    frac = np.clip(frac, 0.0, 1.0)
    vel = vlo + frac * (vhi - vlo)
    if sum_:
        state.v[sel, vdim] += vel
    else:
        state.v[sel, vdim] = vel
