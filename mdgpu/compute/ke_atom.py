"""compute ke/atom: each atom's kinetic energy 1/2 m v^2 (energy units, mvv2e); 0 outside
the group."""
from __future__ import annotations

import numpy as np

from ..styles import compute_style
from .base import Compute


@compute_style("ke/atom")
class ComputeKEAtom(Compute):
    peratom_flag = True

    def compute_peratom(self, sim):
        st = sim.state
        v = st.v
        ke = 0.5 * sim.units.mvv2e * st.per_atom_mass() * (v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1] + v[:, 2] * v[:, 2])
        ke[~st.in_group(self.bit)] = 0.0
        return ke
