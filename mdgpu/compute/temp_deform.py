"""``compute ID GROUP temp/deform``: temperature after removing the streaming velocity of a
deforming box (LAMMPS's compute temp/deform): the bias of an atom at lamda coordinates l is
h_rate l + h_ratelo (h_rate = rates of lx ly lz yz xz xy, h_ratelo = rates of the lo
bounds, both set by fix deform; zero without one); dof as compute temp.

Evaluated on the host copy of the state in float64, atoms summed in storage order as
LAMMPS's loop (see _host_temp). For a thermostat on a device backend (fix nvt, nvt/sllod,
temp/rescale, temp/berendsen, temp/csvr on cuda) the temperature and tensor are reduced on
the device instead (``deform_thermal_into``: the box and rates are fix deform's host values,
passed to the kernels), and the scale v = b + factor (v - b) is one device kernel
(``deform_scale_v``, the factor read from the fix's device scalar), so a step copies nothing.

The bias a thermostat removes and restores is the streaming velocity at the moment of the
scaling (LAMMPS's remove_bias_all evaluates it then, after fix deform may have moved the box
since the temperature), and fix langevin's is every atom's (its per-atom remove_bias)."""
from __future__ import annotations

import numpy as np
from numba import njit

from ..errors import MdgpuError
from ..styles import compute_style
from ._host_temp import HostBiasTemp
from .temp import KE_TENSOR, scale_slot


def streaming_velocity(box, x):
    """(N x 3) h_rate lamda + h_ratelo at positions ``x`` (velocity units), LAMMPS's order."""
    hr = getattr(box, "h_rate", None)
    hl = getattr(box, "h_ratelo", None)
    if hr is None:
        return np.zeros_like(x)
    lam = box.x2lamda(x)
    b = np.empty_like(x)
    b[:, 0] = hr[0] * lam[:, 0] + hr[5] * lam[:, 1] + hr[4] * lam[:, 2] + hl[0]
    b[:, 1] = hr[1] * lam[:, 1] + hr[3] * lam[:, 2] + hl[1]
    b[:, 2] = hr[2] * lam[:, 2] + hl[2]
    return b


@njit(cache=True)
def _sum_mvv(m, vt):
    """sum m |vt|^2 atom after atom (LAMMPS's loop order)."""
    t = 0.0
    for i in range(vt.shape[0]):
        t += (vt[i, 0] * vt[i, 0] + vt[i, 1] * vt[i, 1] + vt[i, 2] * vt[i, 2]) * m[i]
    return t


@compute_style("temp/deform")
class ComputeTempDeform(HostBiasTemp):
    @classmethod
    def from_args(cls, compute_id, group, bit, args, sim):
        if args:
            raise MdgpuError("Illegal compute temp/deform command")
        return cls(compute_id, group, bit)

    def init(self, sim):
        super().init(sim)
        deform = [f for f in sim.fixes if getattr(f, "style", "") == "deform"]
        if not deform:
            sim.reporter.warning(sim, "Using compute temp/deform with no fix deform defined")
        elif deform[0].remap == "x":
            sim.reporter.warning(sim, "Using compute temp/deform with inconsistent fix deform remap option")

    def bias(self, sim):
        st = sim.state
        b = streaming_velocity(st.box, st.x)
        b[~st.in_group(self.bit)] = 0.0
        return b

    def compute_scalar(self, sim):
        if self.dynamic or self.sc is None:
            self.dof_compute(sim)
        self._check_dof()
        _, m, vt = self._thermal(sim)
        return float(_sum_mvv(np.ascontiguousarray(m), np.ascontiguousarray(vt))) * self.tfactor

    # --- a thermostat's temperature on a device backend (sc on the device) --------------------
    @staticmethod
    def _on_device(sim, sc):
        return not sc.on_host and hasattr(sim.backend, "deform_thermal_into")

    def temperature_into(self, sim, sc, base, be=None):
        if not self._on_device(sim, sc):
            return super().temperature_into(sim, sc, base, be)
        if self.dynamic:
            self.dof_compute(sim)
        self._check_dof()
        sim.backend.deform_thermal_into(sim.state, self.bit, sc, base)
        sim.backend.scalar_program(scale_slot, sc, base, self.tfactor)

    def tensor_into(self, sim, sc, base, be=None):
        if not self._on_device(sim, sc):
            return super().tensor_into(sim, sc, base, be)
        sim.backend.deform_thermal_into(sim.state, self.bit, sc, base + KE_TENSOR, tensor=True)

    def scale_bias(self, sim):
        return self.bias(sim)  # at the current x and box, as LAMMPS's remove_bias_all

    def scale_v(self, sim, bit, sc, factor_slot, base, be=None):
        if not self._on_device(sim, sc):
            return super().scale_v(sim, bit, sc, factor_slot, base, be)
        sim.backend.deform_scale_v(sim.state, self.bit, bit, sc, factor_slot)

    def langevin_bias(self, sim):
        st = sim.state
        if self.sc is not None and not self.sc.on_host and hasattr(sim.backend, "bias_streaming"):
            return sim.backend.bias_streaming(st)
        return streaming_velocity(st.box, st.x)
