"""``compute ID GROUP temp/region REGION``: temperature of the group's atoms inside a region
(LAMMPS's compute temp/region): dof = dim N_inside - extra_dof, counted at every evaluation;
the velocities of atoms outside the region are its bias (a thermostat leaves them alone).

Region membership is evaluated on the host (the region classes are host geometry): on a
device backend the state is synced for each evaluation, and a thermostat cannot use it
there (NotSupportedError); on host backends it acts on the live arrays.
"""
from __future__ import annotations

import numpy as np

from ..errors import MdgpuError, NotSupportedError
from ..styles import compute_style
from .temp import KE_TENSOR, TempCompute


@compute_style("temp/region")
class ComputeTempRegion(TempCompute):
    tempbias = True

    def __init__(self, compute_id, group, bit, region):
        super().__init__(compute_id, group, bit)
        self.region = region

    @classmethod
    def from_args(cls, compute_id, group, bit, args, sim):
        if len(args) != 1:
            raise MdgpuError("Illegal compute temp/region command")
        region = getattr(sim, "regions", {}).get(args[0])
        if region is None:
            raise MdgpuError(f"Region {args[0]} for compute temp/region does not exist")
        return cls(compute_id, group, bit, region)

    def _inside(self, sim, bit=None):
        st = sim.state
        sim.backend.sync_to_host(st)
        return st.in_group(self.bit if bit is None else bit) & self.region.contains(st.x)

    dof_changes = True

    def dof_compute(self, sim):
        self.natoms_temp = int(self._inside(sim).sum())
        self._set_dof(sim, sim.dimension * self.natoms_temp - self._extra(sim))

    def _host(self, sc, what):
        if not sc.on_host:
            raise NotSupportedError(f"compute temp/region used by {what} is not supported by mdgpu on a "
                                    "device backend")
        return sc.data

    def compute_scalar(self, sim):
        st = sim.state
        sel = self._inside(sim)
        count = int(sel.sum())
        m = st.per_atom_mass()[sel]
        v = st.v[sel]
        t = float((m * (v * v).sum(axis=1)).sum())
        self.natoms_temp = count
        dof = sim.dimension * count - self._extra(sim)
        if dof < 0 and count > 0:
            raise MdgpuError("Temperature compute degrees of freedom < 0")
        self._set_dof(sim, dof)
        u = sim.units
        return u.mvv2e * t / (dof * u.boltz) if dof > 0 else 0.0

    def compute_vector(self, sim):
        st = sim.state
        sel = self._inside(sim)
        m = st.per_atom_mass()[sel]
        v = st.v[sel]
        pairs = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))
        return np.array([float((m * v[:, a] * v[:, b]).sum()) for a, b in pairs]) * sim.units.mvv2e

    def temperature_into(self, sim, sc, base, be=None):
        self._host(sc, "a thermostat")[base] = self.compute_scalar(sim)

    def tensor_into(self, sim, sc, base, be=None):
        self._host(sc, "a thermostat")[base + KE_TENSOR:base + KE_TENSOR + 6] = \
            self.compute_vector(sim) / sim.units.mvv2e

    def scale_v(self, sim, bit, sc, factor_slot, base, be=None):
        data = self._host(sc, "a thermostat")
        st = sim.state
        inside = st.in_group(bit) & self.region.contains(st.x)
        st.v[inside] *= data[factor_slot]

    def langevin_bias(self, sim):
        """Every atom's bias for fix langevin: the whole velocity outside the region (LAMMPS's
        remove_bias), host state only."""
        if self.sc is not None and not self.sc.on_host:
            raise NotSupportedError("fix langevin with compute temp/region is not supported by mdgpu on a "
                                    "device backend")
        st = sim.state
        out = ~self.region.contains(st.x)
        b = np.zeros_like(st.v)
        b[out] = st.v[out]
        return b

    def bias_all(self, sim):
        """The whole velocity of the group's atoms outside the region (host state)."""
        st = sim.state
        out = st.in_group(self.bit) & ~self.region.contains(st.x)
        b = np.zeros_like(st.v)
        b[out] = st.v[out]
        return b
