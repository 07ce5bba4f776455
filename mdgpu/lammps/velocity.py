"""``velocity GROUP create|set|scale|ramp|zero``: LAMMPS's velocity commands, reproduced.

``create``: raw triples come from RanPark (per atom id for ``loop all``, storage order for
``loop local``, per coordinate for ``loop geom``), are scaled by 1/sqrt(m), optionally
stripped of linear and angular momentum, then rescaled to temperature T with the group's
dof = dim N - dim (2-D: vz set to 0), with the unit style's kB and mvv2e (velocities in distance/time units).

``temp CID`` / ``bias yes`` (LAMMPS's semantics): ``create`` and ``scale`` take the temperature
from compute CID; with ``bias yes`` its velocity bias (the flow a temp/partial, temp/com,
temp/region, temp/ramp or temp/profile compute subtracts) is removed from the compute's group
before and restored after, so only the thermal part is drawn or scaled (``create``: measured
by a plain temp compute of the velocity group, the draw not touching the bias).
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


class Bias:
    """A temperature compute's velocity bias over its group (host arrays), removed from and
    restored to the velocities as LAMMPS's remove_bias_all / restore_bias_all."""

    def __init__(self, comp, sim):
        self.comp, self.sim = comp, sim
        self.sel = sim.state.in_group(comp.bit)
        self.b = comp.bias_all(sim)

    def remove(self):
        self.sim.state.v[self.sel] -= self.b[self.sel]

    def reapply(self):
        if hasattr(self.comp, "reapply_bias_all"):
            self.comp.reapply_bias_all(self.sim)

    def restore(self):
        self.sim.state.v[self.sel] += self.b[self.sel]


def rescale(state, sel, t_old, t_new):
    """v *= sqrt(t_new / t_old) for the selected atoms (LAMMPS's Velocity::rescale)."""
    if t_old == 0.0:
        raise MdgpuError("Attempting to rescale a 0.0 temperature")
    state.v[sel] *= np.sqrt(t_new / t_old)


def velocity_create(state: State, t_target: float, seed: int, dist: str = "uniform",
                    loop: str = "all", mom: bool = True, rot: bool = False, sel=None,
                    storage_order=None, units=LJ, temperature=None, bias=None) -> None:
    """Assign random velocities at temperature ``t_target`` (temperature units) to the selected atoms.

    ``storage_order``: storage indices in LAMMPS's storage order (``loop local`` walks it);
    default: the order atoms are stored in ``state``. ``temperature``: a callable giving the
    temperature to rescale from (default: the group's, dof = dim N - dim); ``bias``: a
    :class:`Bias` removed before the draw and restored after the rescale."""
    if seed <= 0:
        raise MdgpuError(f"seed must be a positive integer, got {seed}")
    if t_target < 0.0:
        raise MdgpuError(f"temperature must not be negative, got {t_target}")
    n = state.natoms
    if n == 0:
        return
    sel = _sel(state, sel)
    if bias is not None:
        bias.remove()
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
    if temperature is None:
        scale_to(state, sel, t_target, what="random", units=units)
    else:
        rescale(state, sel, temperature(), t_target)
    if bias is not None:
        bias.reapply()
        bias.restore()


def velocity_set(state, sel, values, scale, sum_=False):
    """values: 3 entries, None for NULL (component unchanged), a number (times ``scale``, the
    lattice spacing or 1) or an array of one value per atom (an atom-style variable: unscaled,
    as LAMMPS's)."""
    if state.box.dimension == 2 and isinstance(values[2], np.ndarray):
        raise MdgpuError("Cannot set variable z velocity for 2d simulation")
    if state.box.dimension == 2 and values[2] is not None and values[2] != 0.0:
        raise MdgpuError("Cannot set non-zero z velocity for 2d simulation")
    for d, val in enumerate(values):
        if val is None:
            continue
        if isinstance(val, np.ndarray):
            state.v[sel, d] = state.v[sel, d] + val[sel] if sum_ else val[sel]
        elif sum_:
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
