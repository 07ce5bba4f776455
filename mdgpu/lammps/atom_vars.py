"""The per-atom side of variable formulas (LAMMPS's atom-style variables).

In an atom-style formula a value is a float or a numpy array of one float64 per atom in
storage order; the evaluator's element-wise operations then give LAMMPS's per-atom result.
This module resolves what only atom-style formulas may name: the atom vectors (id mass type
x y z vx vy vz fx fy fz), per-atom computes and fixes, and gmask/rmask/grmask; and gives
LAMMPS's refusals where an equal- or vector-style formula names them. Values are read from
the host copy of the state (a device backend copies it on the steps a consumer asks).
"""
from __future__ import annotations

import re

import numpy as np

from ..compute.base import Demand, NOTHING
from ..errors import MdgpuError

ATOM_VECTORS = ("id", "mass", "type", "mol", "radius", "q", "x", "y", "z", "vx", "vy", "vz",
                "fx", "fy", "fz")
UNALLOCATED = ("mol", "radius", "q")  # atom_style atomic has none of them
MASK_FUNCS = ("gmask", "rmask", "grmask")
_COLUMNS = {"x": ("x", 0), "y": ("x", 1), "z": ("x", 2), "vx": ("v", 0), "vy": ("v", 1),
            "vz": ("v", 2), "fx": ("f", 0), "fy": ("f", 1), "fz": ("f", 2)}


def host_state(sim):
    st = sim.state
    sim.backend.sync_to_host(st)
    return st


def atom_vector(sim, word, mode, error):
    """The atom vector ``word`` in a formula of ``mode`` (equal | vector | atom)."""
    if mode != "atom":
        raise MdgpuError(f"Atom vector in {mode}-style variable formula")
    if word in UNALLOCATED:
        raise MdgpuError(f"Variable uses atom property '{word}' that isn't allocated")
    st = host_state(sim)
    if word == "id":
        return st.ids.astype(np.float64)
    if word == "type":
        return st.types.astype(np.float64)
    if word == "mass":
        return np.asarray(st.per_atom_mass(), dtype=np.float64)
    arr, d = _COLUMNS[word]
    return np.array(getattr(st, arr)[:, d], dtype=np.float64)


def custom_vector(sim, word, bracket, mode, error):
    """A fix property/atom value in a formula: i_name / d_name (per-atom, atom-style only),
    i2_name[k] / d2_name[k] (column k); i_name[ID] needs LAMMPS's atom map, which mdgpu lacks."""
    is_array = word[1] == "2"
    name = word[3:] if is_array else word[2:]
    st = host_state(sim)
    arr = st.custom.get(f"{word[0]}_{name}")
    if arr is None or (arr.ndim == 2) != is_array or (is_array and not bracket):
        raise error(f"Invalid custom atom property reference {word} in variable formula")
    if bracket and not is_array or bracket and bracket.count("[") > 1:
        raise MdgpuError("Referenced custom atom property in variable formula without atom map")
    if mode != "atom":
        raise error("Invalid syntax in variable formula")
    if is_array:
        col = int(bracket.strip("[]"))
        if not 1 <= col <= arr.shape[1]:
            raise error(f"Invalid custom atom property reference {word} in variable formula")
        return arr[:, col - 1].astype(np.float64)
    return arr.astype(np.float64)


def peratom_source(src, sim, index, what, mode, error):
    """Column ``index`` (0: the vector) of a per-atom compute or fix, in an atom-style formula."""
    if mode != "atom":
        raise error(f"Per-atom {what} in {mode}-style variable formula")
    cols = getattr(src, "size_peratom_cols", 0)
    if index and index > cols:
        raise error(f"Variable formula {what} array is accessed out-of-range")
    if what == "compute":
        vals = src.peratom(sim)
    else:
        vals = src.peratom(sim) if hasattr(src, "peratom") else src.compute_peratom(sim)
    vals = np.asarray(vals, dtype=np.float64)
    return np.array(vals[:, index - 1] if index else vals)


def mask_function(sim, func, args, mode, error):
    """gmask(group), rmask(region), grmask(group,region): 1 for the atoms in them, else 0."""
    if mode != "atom":
        raise error(f"{func.capitalize()} function in {mode}-style variable formula")
    need = 2 if func == "grmask" else 1
    if len(args) != need:
        raise error(f"Invalid {func}() function in variable formula")
    st = host_state(sim)
    sel = np.ones(st.natoms, dtype=bool)
    if func in ("gmask", "grmask"):
        if not sim.groups.exists(args[0]):
            raise error(f"Group ID {args[0]} in variable formula does not exist")
        sel &= st.in_group(sim.groups.bit(args[0]))
    if func in ("rmask", "grmask"):
        region = getattr(sim, "regions", {}).get(args[-1])
        if region is None:
            raise error(f"Region {args[-1]} in variable formula does not exist")
        sel &= region.contains(st.x)
    return sel.astype(np.float64)


def per_atom(sim, value):
    """``value`` as one float64 per atom (a scalar formula gives every atom the same)."""
    n = sim.state.natoms
    if isinstance(value, np.ndarray):
        if value.shape != (n,):
            raise MdgpuError("atom-style variable formula does not give one value per atom")
        return value.astype(np.float64, copy=False)
    return np.full(n, float(value))


_REF = re.compile(r"\b([cv])_([A-Za-z0-9_]+)")
_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def formula_demand(variables, name, energy_words, virial_words, seen=None):
    """What evaluating variable ``name`` needs from a step's force evaluation: the demand
    of every compute it (or a variable it names) references, energy/virial for thermo words."""
    seen = set() if seen is None else seen
    if name in seen or name not in variables.vars:
        return NOTHING
    seen.add(name)
    style, vals = variables.vars[name]
    if style not in ("equal", "vector", "atom"):
        return NOTHING
    text = vals[0]
    d = NOTHING
    computes = getattr(variables.sim, "computes", {}) or {}
    for kind, rid in _REF.findall(text):
        if kind == "c" and rid in computes:
            d = d | computes[rid].demand
        elif kind == "v":
            d = d | formula_demand(variables, rid, energy_words, virial_words, seen)
    words = set(_WORD.findall(text))
    return d | Demand(energy=bool(words & set(energy_words)), virial=bool(words & set(virial_words)))
