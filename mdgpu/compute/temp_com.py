"""``compute ID GROUP temp/com``: temperature after subtracting the group's centre-of-mass
velocity (LAMMPS's compute temp/com); the vcm is its bias. dof as compute temp."""
from __future__ import annotations

import numpy as np

from ..styles import compute_style
from .temp import KE_TENSOR, TempCompute, sum_tensor_diagonal

# From base: 0 kinetic sum, 1..6 KE tensor, 7 group mass, 8..10 vcm, 11..13 and 14..16 what
# scale_v subtracts and adds back.
MASS, VCM, REMOVE, RESTORE = 7, 8, 11, 14


def vcm_program(s, base, unused):
    """vcm = (sum m v) / M when M > 0 (LAMMPS's Group::vcm)."""
    b = int(base)
    m = s[b + MASS]
    if m > 0.0:
        for d in range(3):
            s[b + VCM + d] /= m


def bias_terms(s, base, factor_slot):
    """-vcm and vcm for scale_v; zeros when the factor is 1 (temp/rescale with no rescale
    due: LAMMPS leaves those velocities untouched, and v - c + c is not always v)."""
    b = int(base)
    keep = s[int(factor_slot)] == 1.0
    for d in range(3):
        c = 0.0 if keep else s[b + VCM + d]
        s[b + REMOVE + d] = -c
        s[b + RESTORE + d] = c


@compute_style("temp/com")
class ComputeTempCOM(TempCompute):
    tempbias = True
    programs = TempCompute.programs + (vcm_program, bias_terms)

    def _vcm(self, sim, sc, base, be):
        be.group_reduce(sim.state, self.bit, "mass", sc, base + MASS)
        be.group_reduce(sim.state, self.bit, "mv", sc, base + VCM)
        be.scalar_program(vcm_program, sc, base)

    def kinetic_into(self, sim, sc, base, be=None):
        be = be or sim.backend
        self._vcm(sim, sc, base, be)
        be.group_reduce(sim.state, self.bit, "ke_tensor", sc, base + KE_TENSOR, center=base + VCM)
        be.scalar_program(sum_tensor_diagonal, sc, base, 7)

    def tensor_into(self, sim, sc, base, be=None):
        be = be or sim.backend
        self._vcm(sim, sc, base, be)
        be.group_reduce(sim.state, self.bit, "ke_tensor", sc, base + KE_TENSOR, center=base + VCM)

    def scale_v(self, sim, bit, sc, factor_slot, base, be=None):
        # v -= vcm; v *= factor; v += vcm (LAMMPS's remove_bias, scale, restore_bias)
        be = be or sim.backend
        be.scalar_program(bias_terms, sc, base, factor_slot)
        be.group_add(sim.state, bit, "v", sc, base + REMOVE)
        be.group_scale_v(sim.state, bit, sc, factor_slot)
        be.group_add(sim.state, bit, "v", sc, base + RESTORE)

    def langevin_bias(self, sim):
        """Every atom's bias for fix langevin: the group's vcm (LAMMPS's compute_scalar then
        remove_bias), reduced on the backend; host N x 3, or the device buffer."""
        be, st = sim.backend, sim.state
        self._vcm(sim, self.sc, 0, be)
        if not self.sc.on_host:
            return be.bias_uniform(st, self.sc, VCM)
        return np.tile(self.sc.data[VCM:VCM + 3], (len(st.v), 1))

    def bias_all(self, sim):
        """The group's centre-of-mass velocity for each of its atoms (host state)."""
        st = sim.state
        sel = st.in_group(self.bit)
        m = st.per_atom_mass()[sel]
        mass = float(m.sum())
        b = np.zeros_like(st.v)
        if mass > 0.0:
            b[sel] = (m[:, None] * st.v[sel]).sum(axis=0) / mass
        return b
