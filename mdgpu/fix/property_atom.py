"""fix property/atom: custom per-atom properties (``i_name`` integers, ``d_name`` doubles,
``i2_name N`` / ``d2_name N`` arrays of N columns), zero for every atom at definition.

The values live in ``state.custom`` on the host only (no kernel reads them; the cuda backend's
reorder reaches them through ``State.follow_ids`` at each sync); they follow their atoms
through every storage permutation and removal. ``set``, atom-style variables, ``dump custom``
and ``compute property/atom`` read and write them by name. LAMMPS's mol/q/rmass/temperature/
heatflow give atomic atoms new physics and are not modelled.
"""
from __future__ import annotations

import numpy as np

from ..errors import MdgpuError, NotSupportedError
from ..parse import integer, logical
from ..styles import fix_style
from .base import Fix

PHYSICAL = ("mol", "q", "rmass", "temperature", "heatflow")


def custom_names(args):
    """[(key, dtype, ncols)] of the words after ``property/atom``: key is the state.custom key
    ("i_name" or "d_name"; an array stores under its i_/d_ name too), ncols 0 for a vector."""
    out, k = [], 0
    while k < len(args):
        w = args[k]
        if w == "ghost":
            if k + 1 >= len(args):
                raise MdgpuError("Illegal fix property/atom command")
            logical(args[k + 1])
            k += 2
            continue
        if w in PHYSICAL:
            raise NotSupportedError(f"fix property/atom {w} is not supported by mdgpu")
        if w.startswith(("i2_", "d2_")):
            if k + 1 >= len(args):
                raise MdgpuError("Illegal fix property/atom command")
            ncols = integer(args[k + 1])
            if ncols < 1:
                raise MdgpuError(f"Invalid array columns number {ncols} in fix property/atom")
            name, k = w[3:], k + 2
        elif w.startswith(("i_", "d_")):
            name, ncols, k = w[2:], 0, k + 1
        else:
            raise MdgpuError("Illegal fix property/atom command")
        if not name:
            raise MdgpuError("Illegal fix property/atom command")
        out.append((w[0] + "_" + name, np.int32 if w[0] == "i" else np.float64, ncols))
    if not out:
        raise MdgpuError("Illegal fix property/atom command")
    return out


@fix_style("property/atom")
class FixPropertyAtom(Fix):
    def __init__(self, fix_id, group, bit, props):
        super().__init__(fix_id, group, bit)
        self.props = props

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        return cls(fix_id, group, bit, custom_names(args))

    def at_definition(self, sim, spacing=None):
        """LAMMPS's names are one namespace over i_ and d_ (a name exists once)."""
        st = sim.state
        taken = {k[2:] for k in st.custom}
        seen = set()
        for key, _, _ in self.props:
            if key[2:] in taken or key[2:] in seen:
                raise MdgpuError("Fix property/atom vector name already exists")
            seen.add(key[2:])
        for key, dtype, ncols in self.props:
            shape = (st.natoms, ncols) if ncols else (st.natoms,)
            st.custom[key] = np.zeros(shape, dtype=dtype)

    def on_unfix(self, sim):
        """LAMMPS's unfix deletes the properties with the fix."""
        for key, _, _ in self.props:
            sim.state.custom.pop(key, None)


def find_custom(state, name):
    """(key, array) of custom property ``name`` (without its i_/d_ prefix), or (None, None)."""
    for key in ("i_" + name, "d_" + name):
        if key in state.custom:
            return key, state.custom[key]
    return None, None
