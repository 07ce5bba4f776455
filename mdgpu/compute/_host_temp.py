"""Temperature computes whose velocity bias is a per-atom field evaluated on the host
(temp/ramp, temp/profile): T = mvv2e sum m |v - b|^2 / (dof kB) over the group, the KE
tensor of v - b, and for a thermostat v = b + factor (v - b) (LAMMPS's remove_bias /
scale / restore_bias), with b the bias of the compute's last temperature evaluation.

Bias fields depend on positions (and for temp/profile on bin averages of velocities), so
they are evaluated on the host copy of the state in float64: on a device backend the state
is synced for each evaluation and a thermostat cannot use the compute there
(NotSupportedError); on host backends it acts on the live arrays.
"""
from __future__ import annotations

import numpy as np

from ..errors import NotSupportedError
from .temp import KE_TENSOR, TempCompute

PAIRS = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))


class HostBiasTemp(TempCompute):
    tempbias = True

    def bias(self, sim):
        """(N x 3) velocity bias of every atom, zeros outside the group (velocity units)."""
        raise NotImplementedError

    def _thermal(self, sim):
        st = sim.state
        sim.backend.sync_to_host(st)
        sel = st.in_group(self.bit)
        b = self.bias(sim)
        self._last_bias = b
        return sel, st.per_atom_mass()[sel], st.v[sel] - b[sel]

    def bias_all(self, sim):
        """The bias remove_bias_all subtracts (after a temperature evaluation), host state."""
        return self.bias(sim)

    def compute_scalar(self, sim):
        if self.dynamic or self.sc is None:
            self.dof_compute(sim)
        self._check_dof()
        _, m, vt = self._thermal(sim)
        return float((m * (vt * vt).sum(axis=1)).sum()) * self.tfactor

    def compute_vector(self, sim):
        _, m, vt = self._thermal(sim)
        return np.array([float((m * vt[:, a] * vt[:, b]).sum()) for a, b in PAIRS]) * sim.units.mvv2e

    def _host(self, sc):
        if not sc.on_host:
            raise NotSupportedError(f"compute {self.style} used by a thermostat is not supported by mdgpu "
                                    "on a device backend")
        return sc.data

    def temperature_into(self, sim, sc, base, be=None):
        self._host(sc)[base] = self.compute_scalar(sim)

    def tensor_into(self, sim, sc, base, be=None):
        self._host(sc)[base + KE_TENSOR:base + KE_TENSOR + 6] = self.compute_vector(sim) / sim.units.mvv2e

    def langevin_bias(self, sim):
        """The bias fix langevin removes (LAMMPS's compute_scalar then remove_bias), host N x 3."""
        if self.sc is not None and not self.sc.on_host:
            raise NotSupportedError(f"fix langevin with compute {self.style} is not supported by mdgpu on a "
                                    "device backend")
        self._thermal(sim)
        return self._last_bias

    def scale_bias(self, sim):
        """The bias scale_v removes and restores: the one of the last temperature evaluation
        (temp/profile's bins, temp/ramp at unchanged positions)."""
        b = getattr(self, "_last_bias", None)
        return self.bias(sim) if b is None else b

    def scale_v(self, sim, bit, sc, factor_slot, base, be=None):
        factor = self._host(sc)[factor_slot]
        if factor == 1.0:  # temp/rescale with no rescale due leaves v untouched, as LAMMPS
            return
        st = sim.state
        b = self.scale_bias(sim)
        grp = st.in_group(self.bit)
        st.v[grp] -= b[grp]
        st.v[st.in_group(bit)] *= factor
        st.v[grp] += b[grp]
