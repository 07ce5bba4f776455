"""Shared by the per-atom computes: the step's per-atom force tallies, group masks, and
per-atom references kept by atom id (LAMMPS keeps them in a fix STORE that travels with its
atoms; here an array indexed by id, so storage reorders and sorts do not disturb them).

Computes read the host state (``sim.state``); the consumer that invokes them (a dump, thermo)
copies a device backend's state to the host first, as it must for its own output.
"""
from __future__ import annotations

import numpy as np

from ..errors import MdgpuError


def step_tallies(sim, what: str):
    """(eatom, vatom) of this step's force evaluation, or LAMMPS's refusal when the step did
    not tally per atom (nobody demanded it before the forces were computed)."""
    res = getattr(sim, "force_result", None)
    if res is None or getattr(sim, "force_step", None) != sim.step or res.eatom is None:
        raise MdgpuError(f"Per-atom {what} was not tallied on needed timestep")
    return res.eatom, res.vatom


def in_group(sim, bit: int) -> np.ndarray:
    return sim.state.in_group(bit)


def by_id(state, values: np.ndarray, sel: np.ndarray) -> np.ndarray:
    """Values of the atoms in ``sel`` scattered into an array indexed by atom id (0 elsewhere)."""
    values = np.asarray(values, dtype=np.float64)
    out = np.zeros((int(state.ids.max()) + 1 if state.natoms else 1,) + values.shape[1:])
    out[state.ids[sel]] = values[sel]
    return out


def lookup_by_id(state, table: np.ndarray) -> np.ndarray:
    """Rows of ``table`` (indexed by atom id) in storage order; atoms created later read 0."""
    ids = state.ids
    out = np.zeros((len(ids),) + table.shape[1:])
    ok = ids < len(table)
    out[ok] = table[ids[ok]]
    return out


def group_bit(sim, name: str, what: str) -> int:
    if not sim.groups.exists(name):
        raise MdgpuError(f"{what} group ID {name} does not exist")
    return sim.groups.bit(name)
