"""compute property/atom: atom attributes as per-atom values (one column per attribute;
a single attribute gives a per-atom vector). Distances in box units; 0 outside the group."""
from __future__ import annotations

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


def attribute(state, name):
    """One attribute of every atom (storage order), as float64."""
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
