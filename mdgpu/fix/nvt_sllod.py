"""``fix ID GROUP nvt/sllod temp TSTART TSTOP TDAMP [psllod yes|no] [fix nvt keywords]``:
Nose-Hoover thermostat with the SLLOD equations of motion for a box deformed by fix deform
with remap v (LAMMPS's fix nvt/sllod; chain of 1 by default, not fix nvt's 3).

The fix creates ``compute ID_temp GROUP temp/deform`` as LAMMPS does; the thermostat acts on
the thermal velocity u = v - (h_rate lamda + h_ratelo): at each chain half step
u <- u factor - dt/2 (h_rate h_inv) u (p-SLLOD: the correction from the lab velocity v),
v = u + streaming velocity, in LAMMPS's operation order. On host backends the update runs on
the host state in float64; on cuda with temp/deform it runs on the device
(``sllod_scale_v``: fix deform's box and rates as launch arguments, no copy per step); a
device run with another biased compute is NotSupportedError.
"""
from __future__ import annotations

import numpy as np

from .. import parse
from ..compute.temp_deform import ComputeTempDeform, streaming_velocity
from ..errors import MdgpuError, NotSupportedError
from ..styles import fix_style
from .nvt import FACTOR, FixNVT

PRESSURE_KEYS = ("iso", "aniso", "tri", "x", "y", "z", "xy", "xz", "yz", "couple")


def shape_product(one, two):
    """LAMMPS's MathExtra::multiply_shape_shape of two upper-triangular shapes (h order)."""
    return np.array([one[0] * two[0], one[1] * two[1], one[2] * two[2],
                     one[1] * two[3] + one[3] * two[2],
                     one[0] * two[4] + one[5] * two[3] + one[4] * two[2],
                     one[0] * two[5] + one[5] * two[1]])


@fix_style("nvt/sllod")
class FixNVTSllod(FixNVT):
    psllod = False

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        if len(args) < 1:
            raise MdgpuError("Illegal fix nvt/sllod command: missing argument(s)")
        words, psllod = [], False
        k = 0
        while k < len(args):
            if args[k] in PRESSURE_KEYS:
                raise MdgpuError("Pressure control can not be used with fix nvt/sllod")
            if args[k] == "psllod":
                if k + 1 >= len(args):
                    raise MdgpuError("Illegal fix nvt/sllod command: missing argument(s)")
                psllod = parse.yesno(args[k + 1], "psllod")
                k += 2
                continue
            words.append(args[k])
            k += 1
        if "temp" not in words:
            raise MdgpuError("Temperature control must be used with fix nvt/sllod")
        if words[0] != "temp":
            idx = words.index("temp")
            words = words[idx:idx + 4] + words[:idx] + words[idx + 4:]
        if "tchain" not in words[4::2]:
            words += ["tchain", "1"]  # LAMMPS's nvt/sllod default chain
        fix = super().from_args(fix_id, group, bit, words)
        if fix.nc_tchain != 1:
            # LAMMPS applies the SLLOD correction at each tloop sub-step; mdgpu's chain keeps
            # only the product of the sub-step factors
            raise NotSupportedError("fix nvt/sllod with tloop > 1 is not supported by mdgpu")
        fix.psllod = psllod
        return fix

    def at_definition(self, sim, spacing=None):
        """LAMMPS's constructor creates the ID_temp compute (temp/deform on the fix's group)."""
        cid = f"{self.id}_temp"
        if cid in sim.computes:
            raise MdgpuError(f"Reuse of compute ID '{cid}'")
        sim.computes[cid] = ComputeTempDeform(cid, self.group, self.bit)
        self.id_temp = cid

    def modify_temp(self, sim, cid):
        comp = getattr(sim, "computes", {}).get(cid)
        if comp is None:
            raise MdgpuError(f"Could not find fix_modify temperature ID {cid}")
        if not comp.tempflag:
            raise MdgpuError(f"Fix_modify temperature ID {cid} does not compute temperature")
        if comp.group != "all":
            sim.reporter.warning(sim, "Temperature for fix modify is not for group all")
        self.id_temp = cid

    def setup(self, sim):
        if getattr(self, "id_temp", None) is None:
            self.at_definition(sim)
        comp = sim.computes.get(self.id_temp)
        if comp is not None and not comp.tempbias:
            raise MdgpuError("Temperature for fix nvt/sllod does not have a bias")
        if comp is not None and not hasattr(comp, "bias"):
            raise NotSupportedError(f"fix nvt/sllod with compute {comp.style} is not supported by mdgpu")
        deform = next((f for f in sim.fixes if getattr(f, "style", "").startswith("deform")), None)
        if deform is None:
            raise MdgpuError("Using fix nvt/sllod with no fix deform defined")
        if deform.remap != "v":
            raise MdgpuError("Using fix nvt/sllod with inconsistent fix deform remap option")
        if getattr(sim.backend, "name", "") == "cuda" and comp is not None and not isinstance(comp, ComputeTempDeform):
            raise NotSupportedError(f"fix nvt/sllod with compute {comp.style} is not supported by mdgpu on the "
                                    "cuda backend")
        deform.prepare(sim)  # the rates this run's temperatures remove
        super().setup(sim)

    def _scale(self, sim):
        """LAMMPS's FixNVTSllod::nh_v_temp on the group's atoms."""
        st = sim.state
        box = st.box
        factor = float(self.sc.values()[FACTOR])
        dthalf = 0.5 * sim.dt
        comp = self.temperature
        if not self.sc.on_host:  # cuda, temp/deform (checked at set-up)
            h2 = shape_product(box.h_rate, box.h_inv)
            sim.backend.sllod_scale_v(st, self.bit, self.sc, FACTOR, dthalf, self.psllod, h2)
            return
        sel = st.in_group(self.bit)
        x, v = st.x[sel], st.v[sel]
        if isinstance(comp, ComputeTempDeform):
            vb = streaming_velocity(box, x)
        else:
            comp.compute_scalar(sim)  # a bias that needs its temperature evaluated first
            vb = comp.bias(sim)[sel]
        h2 = shape_product(box.h_rate, box.h_inv)
        u = v if self.psllod else v - vb
        d0 = h2[0] * u[:, 0] + h2[5] * u[:, 1] + h2[4] * u[:, 2]
        d1 = h2[1] * u[:, 1] + h2[3] * u[:, 2]
        d2 = h2[2] * u[:, 2]
        w = v - vb
        w[:, 0] = w[:, 0] * factor - dthalf * d0
        w[:, 1] = w[:, 1] * factor - dthalf * d1
        w[:, 2] = w[:, 2] * factor - dthalf * d2
        st.v[sel] = w + vb
