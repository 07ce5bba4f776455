"""Per-atom references (``c_ID``, ``c_ID[i]``, ``f_ID``, ``f_ID[i]``, ``v_name``) shared by the
styles that read per-atom values of other computes, fixes and atom-style variables (fix
ave/atom, store/state, ave/chunk; compute reduce): LAMMPS's refusals, worded with the
reader's name, the values of one reference, and tables of values kept by atom id.
"""
from __future__ import annotations

import numpy as np

from ..errors import MdgpuError
from .base import NOTHING


def find_fix(sim, fid):
    """The fix with ID ``fid``, or None."""
    return next((f for f in sim.fixes if f.id == fid), None)


def _capital(owner: str) -> str:
    return owner[0].upper() + owner[1:]


def peratom_source(sim, kind, rid, owner):
    """(compute or fix, its per-atom columns (0 = a vector), the refusals' prefix) for a ``c_``
    (``kind`` 'c') or ``f_`` reference of ``owner`` (e.g. 'fix ave/atom'); LAMMPS's refusals
    when it does not exist or has no per-atom values."""
    if kind == "c":
        src = getattr(sim, "computes", {}).get(rid)
        if src is None:
            raise MdgpuError(f"Compute ID {rid} for {owner} does not exist")
        what = "compute"
    else:
        src = find_fix(sim, rid)
        if src is None:
            raise MdgpuError(f"Fix ID {rid} for {owner} does not exist")
        what = "fix"
    prefix = f"{_capital(owner)} {what} {rid}"
    if not getattr(src, "peratom_flag", False):
        raise MdgpuError(f"{prefix} does not calculate per-atom values")
    return src, getattr(src, "size_peratom_cols", 0), prefix


def check_column(prefix, idx, cols, article="a "):
    """LAMMPS's refusals of column ``idx`` (1-based, 0 = the vector) of a per-atom source with
    ``cols`` columns (fix store/state words them without the article)."""
    if idx == 0 and cols:
        raise MdgpuError(f"{prefix} does not calculate {article}per-atom vector")
    if idx and not cols:
        raise MdgpuError(f"{prefix} does not calculate {article}per-atom array")
    if idx > cols:
        raise MdgpuError(f"{prefix} array is accessed out-of-range")


def atom_variable(sim, name, owner):
    """LAMMPS's checks of a ``v_name`` per-atom reference of ``owner``: the variable exists
    and is atom-style."""
    vs = getattr(sim, "variables", None)
    if vs is None or not vs.exists(name):
        raise MdgpuError(f"Variable name {name} for {owner} does not exist")
    if not vs.is_atom_style(name):
        raise MdgpuError(f"{_capital(owner)} variable {name} is not atom-style variable")


def check_refs_exist(sim, refs, owner):
    """LAMMPS's init-time refusals of ``owner``: the (kind, id) references still exist."""
    for kind, rid in refs:
        if kind == "c" and rid not in sim.computes:
            raise MdgpuError(f"Compute ID {rid} for {owner} does not exist")
        if kind == "f" and find_fix(sim, rid) is None:
            raise MdgpuError(f"Fix ID {rid} for {owner} does not exist")
        if kind == "v" and (getattr(sim, "variables", None) is None or not sim.variables.exists(rid)):
            raise MdgpuError(f"Variable name {rid} for {owner} does not exist")


def peratom_values(sim, kind, rid, idx):
    """The per-atom values (storage order, float64) of reference ``kind``_``rid``[``idx``]."""
    if kind == "v":
        return np.asarray(sim.variables.evaluate_atom(rid), dtype=np.float64)
    src = sim.computes[rid] if kind == "c" else find_fix(sim, rid)
    vals = np.asarray(src.peratom(sim), dtype=np.float64)
    return vals[:, idx - 1] if idx else vals


def refs_demand(sim, refs):
    """What the step's force evaluation must produce for per-atom references ``refs``
    ((kind, id) pairs; kinds other than 'c' and 'v' need nothing)."""
    d = NOTHING
    for kind, rid in refs:
        if kind == "c" and rid in sim.computes:
            d = d | sim.computes[rid].demand
        elif kind == "v" and sim.variables is not None:
            d = d | sim.variables.demand(rid)
    return d


def id_table(state, ncols, table=None):
    """A zeroed (max id + 1) x ``ncols`` table by atom id, or ``table`` grown to cover the
    ids of ``state`` (rows kept; ids created since read 0)."""
    need = int(state.ids.max()) + 1 if state.natoms else 1
    if table is None:
        return np.zeros((need, ncols))
    if need > len(table):
        table = np.vstack([table, np.zeros((need - len(table), ncols))])
    return table
