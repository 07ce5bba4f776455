"""``compute ID GROUP temp/partial XFLAG YFLAG ZFLAG``: temperature from the flagged velocity
components only (LAMMPS's compute temp/partial): dof = nper N - nper/dim extra_dof with nper
the number of flags set; the others are its bias, left alone by a thermostat that uses it."""
from __future__ import annotations

import numpy as np

from ..errors import MdgpuError
from ..styles import compute_style
from .temp import KE_TENSOR, TempCompute, sum_tensor_diagonal

FACTORS = 10  # base + 10 .. base + 12: per-component velocity factors of scale_v


def partial_factors(s, slot, code):
    """s[base+FACTORS+d] = s[slot] for the flagged components d, 1 for the others; code =
    flags + 8 base (flags: bit 0 x, bit 1 y, bit 2 z)."""
    c = int(code)
    flags, b = c % 8, c // 8
    f = s[int(slot)]
    s[b + FACTORS] = f if flags & 1 else 1.0
    s[b + FACTORS + 1] = f if flags & 2 else 1.0
    s[b + FACTORS + 2] = f if flags & 4 else 1.0


@compute_style("temp/partial")
class ComputeTempPartial(TempCompute):
    tempbias = True
    programs = TempCompute.programs + (partial_factors,)

    def __init__(self, compute_id, group, bit, xflag, yflag, zflag):
        super().__init__(compute_id, group, bit)
        self.flags = (xflag, yflag, zflag)
        self.code = xflag + 2 * yflag + 4 * zflag

    @classmethod
    def from_args(cls, compute_id, group, bit, args, sim):
        if len(args) != 3:
            raise MdgpuError("Illegal compute temp/partial command")
        try:
            flags = [int(a) for a in args]
        except ValueError:
            raise MdgpuError("Illegal compute temp/partial command") from None
        if any(f not in (0, 1) for f in flags):
            raise MdgpuError("Illegal compute temp/partial command")
        if flags[2] and sim.dimension == 2:
            raise MdgpuError("Compute temp/partial cannot use vz for 2d systemx")
        return cls(compute_id, group, bit, *flags)

    def dof_compute(self, sim):
        self.natoms_temp = int(sim.state.in_group(self.bit).sum())
        nper = sum(self.flags)
        dof = nper * self.natoms_temp
        dof -= (1.0 * nper / sim.dimension) * self._extra(sim)
        self._set_dof(sim, dof)

    def kinetic_into(self, sim, sc, base, be=None):
        be = be or sim.backend
        be.group_reduce(sim.state, self.bit, "ke_tensor", sc, base + KE_TENSOR)
        be.scalar_program(sum_tensor_diagonal, sc, base, self.code)

    def tensor_weights(self):
        x, y, z = self.flags
        return np.array([x, y, z, x * y, x * z, y * z], dtype=np.float64)

    def scale_v(self, sim, bit, sc, factor_slot, base, be=None):
        be = be or sim.backend
        be.scalar_program(partial_factors, sc, factor_slot, self.code + 8 * base)
        be.group_scale_v3(sim.state, bit, sc, base + FACTORS)

    def langevin_bias(self, sim):
        """Every atom's bias for fix langevin (LAMMPS's remove_bias: the unflagged components
        of v) on the backend: host N x 3, or the device buffer."""
        st = sim.state
        keep = [not f for f in self.flags]
        if self.sc is not None and not self.sc.on_host:
            return sim.backend.bias_components(st, keep)
        b = np.zeros_like(st.v)
        for d, k in enumerate(keep):
            if k:
                b[:, d] = st.v[:, d]
        return b

    # --- the velocity command's bias (host state) ---------------------------------------
    def bias_all(self, sim):
        """The unflagged components of the group's velocities (LAMMPS's remove_bias_all)."""
        st = sim.state
        b = np.zeros_like(st.v)
        sel = st.in_group(self.bit)
        for d, f in enumerate(self.flags):
            if not f:
                b[sel, d] = st.v[sel, d]
        return b

    def reapply_bias_all(self, sim):
        """Zero the unflagged components the velocity command just drew (LAMMPS's
        reapply_bias_all), so restoring the bias gives them back their old values."""
        st = sim.state
        sel = st.in_group(self.bit)
        for d, f in enumerate(self.flags):
            if not f:
                st.v[sel, d] = 0.0
