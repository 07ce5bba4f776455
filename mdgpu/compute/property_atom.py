"""compute property/atom: atom attributes as per-atom values (one column per attribute;
a single attribute gives a per-atom vector). Distances in box units; 0 outside the group."""
from __future__ import annotations

import re

import numpy as np

from ..errors import MdgpuError, NotSupportedError
from ..styles import compute_style
from .base import Compute

AXIS = {"x": 0, "y": 1, "z": 2}
SUPPORTED = ("id", "type", "mass", "x", "y", "z", "xs", "ys", "zs", "xu", "yu", "zu",
             "ix", "iy", "iz", "vx", "vy", "vz", "fx", "fy", "fz")
# Attributes of other atom styles LAMMPS's property/atom knows; atomic atoms have none of them.
OTHER_STYLES = ("mol", "proc", "q", "mux", "muy", "muz", "mu", "radius", "diameter", "omegax", "omegay",
                "omegaz", "angmomx", "angmomy", "angmomz", "tqx", "tqy", "tqz", "heatflow", "temperature",
                "xsu", "ysu", "zsu", "nbonds", "buckling", "quatw", "quati", "quatj", "quatk")


CUSTOM = re.compile(r"^([id])(2?)_([A-Za-z0-9_]+?)(?:\[(\d+)\])?$")


def custom_attribute(state, name):
    """A fix property/atom value of every atom: i_name, d_name, i2_name[k], d2_name[k]."""
    m = CUSTOM.match(name)
    kind, is_array, prop, col = m.group(1), m.group(2), m.group(3), m.group(4)
    arr = state.custom.get(f"{kind}_{prop}")
    if arr is None or (arr.ndim == 2) != bool(is_array):
        raise MdgpuError(f"Compute property/atom property {prop} does not exist")
    if is_array and col is None:
        raise MdgpuError(f"Compute property/atom custom array {prop} is not indexed")
    if is_array:
        return arr[:, int(col) - 1].astype(np.float64)
    return arr.astype(np.float64)


def attribute(state, name):
    """One attribute of every atom (storage order), as float64."""
    if CUSTOM.match(name):
        return custom_attribute(state, name)
    box = state.box
    if name == "id":
        return state.ids.astype(np.float64)
    if name == "type":
        return state.types.astype(np.float64)
    if name == "mass":
        return state.per_atom_mass().astype(np.float64)
    d = AXIS[name[-1]] if name[0] in "vfi" else AXIS[name[0]]
    if name in ("x", "y", "z"):
        return state.x[:, d].copy()
    if name in ("xs", "ys", "zs"):
        if box.triclinic:  # lamda coordinates, as LAMMPS's
            return box.x2lamda(state.x)[:, d]
        return (state.x[:, d] - box.lo[d]) / box.lengths[d]
    if name in ("xu", "yu", "zu"):
        if box.triclinic:
            return state.unwrapped()[:, d]
        return state.x[:, d] + state.image[:, d] * box.lengths[d]
    if name[0] == "i":
        return state.image[:, d].astype(np.float64)
    if name[0] == "v":
        return state.v[:, d].copy()
    return state.f[:, d].copy()


@compute_style("property/atom")
class ComputePropertyAtom(Compute):
    peratom_flag = True

    def __init__(self, compute_id, group="all", bit=1, names=("id",)):
        super().__init__(compute_id, group, bit)
        self.names = tuple(names)
        self.size_peratom_cols = 0 if len(self.names) == 1 else len(self.names)

    @classmethod
    def from_args(cls, compute_id, group, bit, args, sim):
        if not args:
            raise MdgpuError("Illegal compute property/atom command")
        for w in args:
            if w in SUPPORTED:
                continue
            if CUSTOM.match(w):  # fix property/atom values: checked against the state now
                if sim is not None and sim.state is not None and sim.state.natoms == 0:
                    continue
                if sim is not None and sim.state is not None:
                    custom_attribute(sim.state, w)
                continue
            if w in OTHER_STYLES or w.startswith(("i_", "d_", "i2_", "d2_")):
                raise NotSupportedError(f"compute property/atom {w} is not supported by mdgpu")
            raise MdgpuError(f"Invalid keyword {w} for compute property/atom command")
        return cls(compute_id, group, bit, args)

    def compute_peratom(self, sim):
        st = sim.state
        cols = np.stack([attribute(st, n) for n in self.names], axis=1) if st.natoms else \
            np.zeros((0, len(self.names)))
        cols[~st.in_group(self.bit)] = 0.0
        return cols[:, 0].copy() if self.size_peratom_cols == 0 else cols
