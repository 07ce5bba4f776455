"""``compute ID GROUP temp/profile XFLAG YFLAG ZFLAG BINSTYLE N... [out tensor|bin]``:
temperature after subtracting the group's average velocity in spatial bins (LAMMPS's compute
temp/profile): the box is cut into NX x NY x NZ equal bins (BINSTYLE x y z xy yz xz xyz), the
flagged components of each atom's velocity lose their bin's average. dof = dim N - extra_dof
- ncount Nbins (ncount: the flagged components), with extra_dof = dim - ncount by default
(the unflagged components' centre of mass; measured against LAMMPS 22Jul2025). ``out bin`` (the per-bin array) is not modelled.
"""
from __future__ import annotations

import numpy as np

from ..errors import MdgpuError, NotSupportedError
from ..styles import compute_style
from ._host_temp import HostBiasTemp

BINSTYLES = {"x": (0,), "y": (1,), "z": (2,), "xy": (0, 1), "yz": (1, 2), "xz": (0, 2), "xyz": (0, 1, 2)}
ILLEGAL = "Illegal compute temp/profile command"


def _atoi(word):
    import re
    m = re.match(r"^\s*[-+]?\d+", word)
    return int(m.group(0)) if m else 0


@compute_style("temp/profile")
class ComputeTempProfile(HostBiasTemp):
    def __init__(self, compute_id, group, bit, flags, nbin):
        super().__init__(compute_id, group, bit)
        self.flags = flags
        self.nbin = nbin  # bins per dimension (x, y, z)
        self.nbins = nbin[0] * nbin[1] * nbin[2]

    @classmethod
    def from_args(cls, compute_id, group, bit, args, sim):
        if len(args) < 4:
            raise MdgpuError(ILLEGAL)
        flags = tuple(_atoi(a) != 0 for a in args[:3])
        if flags[2] and sim.dimension == 2:
            raise MdgpuError("Compute temp/profile cannot use vz for 2d systemx")
        style = args[3]
        dims = BINSTYLES.get(style)
        if dims is None or len(args) < 4 + len(dims):
            raise MdgpuError(ILLEGAL)
        if 2 in dims and sim.dimension == 2:
            raise MdgpuError("Compute temp/profile cannot bin z for 2d systems")
        nbin = [1, 1, 1]
        for k, d in enumerate(dims):
            nbin[d] = _atoi(args[4 + k])
        k = 4 + len(dims)
        while k < len(args):
            if args[k] == "out" and k + 1 < len(args) and args[k + 1] in ("tensor", "bin"):
                if args[k + 1] == "bin":
                    raise NotSupportedError("compute temp/profile out bin is not supported by mdgpu")
                k += 2
            else:
                raise MdgpuError(ILLEGAL)
        if nbin[0] * nbin[1] * nbin[2] <= 0:
            raise MdgpuError(ILLEGAL)
        return cls(compute_id, group, bit, flags, tuple(nbin))

    def _extra(self, sim):
        return sim.dimension - sum(self.flags) if self.extra_dof is None else self.extra_dof

    def dof_compute(self, sim):
        self.natoms_temp = int(sim.state.in_group(self.bit).sum())
        dim = sim.dimension
        self._set_dof(sim, dim * self.natoms_temp - self._extra(sim) - sum(self.flags) * self.nbins)

    def bins(self, sim):
        """Bin index of every atom (LAMMPS's bin_assign: periodic wrap, clamped)."""
        st = sim.state
        box = st.box
        lo, hi = np.asarray(box.lo, float), np.asarray(box.hi, float)
        prd = hi - lo
        idx = np.zeros(st.natoms, dtype=np.int64)
        stride = (1, self.nbin[0], self.nbin[0] * self.nbin[1])
        for d in range(3):
            n = self.nbin[d]
            if n <= 1:
                continue
            c = st.x[:, d].copy()
            if box.periodic[d]:
                c = np.where(c < lo[d], c + prd[d], c)
                c = np.where(c >= hi[d], c - prd[d], c)
            ib = ((c - lo[d]) * (n / prd[d])).astype(np.int64)
            idx += stride[d] * np.clip(ib, 0, n - 1)
        return idx

    def bias(self, sim):
        st = sim.state
        sel = st.in_group(self.bit)
        ib = self.bins(sim)[sel]
        count = np.bincount(ib, minlength=self.nbins).astype(np.float64)
        b = np.zeros_like(st.v)
        for d in range(3):
            if not self.flags[d]:
                continue
            s = np.bincount(ib, weights=st.v[sel, d], minlength=self.nbins)
            ave = np.where(count > 0.0, s / np.where(count > 0.0, count, 1.0), 0.0)
            b[sel, d] = ave[ib]
        return b
