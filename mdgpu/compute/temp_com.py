"""``compute ID GROUP temp/com``: temperature after subtracting the group's centre-of-mass
velocity (LAMMPS's compute temp/com); the vcm is its bias. dof as compute temp."""
from __future__ import annotations

from ..styles import compute_style
from .temp import KE_TENSOR, TempCompute, sum_tensor_diagonal

# From base: 0 kinetic sum, 1..6 KE tensor, 7 group mass, 8..10 vcm, 11..13 -vcm.
MASS, VCM, NEG_VCM = 7, 8, 11


def vcm_program(s, base, unused):
    """vcm = (sum m v) / M when M > 0 (LAMMPS's Group::vcm), and -vcm for the bias removal."""
    b = int(base)
    m = s[b + MASS]
    for d in range(3):
        if m > 0.0:
            s[b + VCM + d] /= m
        s[b + NEG_VCM + d] = -s[b + VCM + d]


@compute_style("temp/com")
class ComputeTempCOM(TempCompute):
    tempbias = True
    programs = TempCompute.programs + (vcm_program,)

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
        be.group_add(sim.state, bit, "v", sc, base + NEG_VCM)
        be.group_scale_v(sim.state, bit, sc, factor_slot)
        be.group_add(sim.state, bit, "v", sc, base + VCM)
