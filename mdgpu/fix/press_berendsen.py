"""``fix ID GROUP press/berendsen iso|aniso|x|y|z Pstart Pstop Pdamp ... [couple none|xyz|xy|yz|xz]
[modulus B] [dilate all|partial]``: LAMMPS's Berendsen barostat. At the end of every step the
pressure P (of the computes LAMMPS's fix creates: ``ID_temp all temp``, ``ID_press all
pressure ID_temp``, pair tail included) is coupled as the couple keyword says and each
controlled dimension is scaled about the box centre by (1 - dt/Pdamp (Ptarget - P)/B)^(1/3),
atoms (all, or the fix group with dilate partial) keeping their fractional coordinates.
Defaults as LAMMPS: couple none (iso sets xyz), modulus 10, dilate all.

Everything lives in one float64 scalar array on the backend (layout below): temperature sums
are group reductions into it, the step's virial is copied into it on the device, the dilation
factors come from a scalar program and Backend.box_dilate moves box and atoms there, so on
cuda a step reads nothing back.
"""
from __future__ import annotations

import math

import numpy as np

from .. import parse
from ..backends.base import Values
from ..compute.base import Demand
from ..errors import MdgpuError, NotSupportedError
from ..styles import fix_style
from ._couple import COUPLES, NONE, XY, XYZ, XZ, YZ, couple_pressure
from .base import Fix, group_dof

ISO, ANISO = 0, 1

# --- scalar layout (float64) ---------------------------------------------------------------
DIM, PSTYLE, PCOUPLE = 0, 1, 2
PFLAG, PSTART, PSTOP, PPERIOD = 3, 6, 9, 12     # 3 each
DT, BULK, TFACTOR, DOF, BOLTZ, NKTV2P, MVV2E, PTAIL, DELTA = range(15, 24)
MVV = 24
MVV6 = 25       # sum m v_a v_b: xx yy zz xy xz yz
VIR = 31        # pair virial of the step, same order
PCUR = 37       # 3
PSCALAR = 40
PVEC = 41       # 6, pressure tensor
# Backend.box_dilate's block: factors, fixed point, then the box's lo and hi (it writes the new ones)
BOXF, FIXED, BOXLO, BOXHI = 47, 50, 53, 56
SIZE = 59


def pb_dilation(s, delta, unused):
    """compute pressure (scalar for iso, tensor otherwise) + couple, then the box factors
    and the fixed point (the box centre) Backend.box_dilate applies; ``delta`` = run fraction."""
    x = s[BOXHI] - s[BOXLO]
    y = s[BOXHI + 1] - s[BOXLO + 1]
    three = s[DIM] > 2.5
    if three:
        inv_volume = 1.0 / (x * y * (s[BOXHI + 2] - s[BOXLO + 2]))
    else:
        inv_volume = 1.0 / (x * y)
    tail = s[PTAIL] * inv_volume
    if int(s[PSTYLE]) == ISO:
        t = s[MVV] * s[TFACTOR]
        w0 = s[VIR] + tail
        w1 = s[VIR + 1] + tail
        if three:
            w2 = s[VIR + 2] + tail
            p = (s[DOF] * s[BOLTZ] * t + w0 + w1 + w2) / 3.0 * inv_volume * s[NKTV2P]
        else:
            p = (s[DOF] * s[BOLTZ] * t + w0 + w1) / 2.0 * inv_volume * s[NKTV2P]
        s[PSCALAR] = p
        s[PCUR] = s[PCUR + 1] = s[PCUR + 2] = p
    else:
        for k in range(6):
            s[PVEC + k] = 0.0
        for k in range(6):
            if three or k == 0 or k == 1 or k == 3:
                w = s[VIR + k] + tail if k < 3 else s[VIR + k]
                s[PVEC + k] = (s[MVV6 + k] * s[MVV2E] + w) * inv_volume * s[NKTV2P]
        t0, t1, t2 = s[PVEC], s[PVEC + 1], s[PVEC + 2]
        s[PCUR], s[PCUR + 1], s[PCUR + 2] = couple_pressure(int(s[PCOUPLE]), t0, t1, t2)
    for i in range(3):
        s[BOXF + i] = 1.0
        s[FIXED + i] = 0.5 * (s[BOXLO + i] + s[BOXHI + i])
        if s[PFLAG + i] > 0.5:
            target = s[PSTART + i] + delta * (s[PSTOP + i] - s[PSTART + i])
            s[BOXF + i] = math.pow(1.0 - s[DT] / s[PPERIOD + i] * (target - s[PCUR + i]) / s[BULK], 1.0 / 3.0)


pb_dilation.device_calls = (couple_pressure,)
ILLEGAL = "Illegal fix press/berendsen command"


@fix_style("press/berendsen")
class FixPressBerendsen(Fix):
    box_change = True
    programs = (pb_dilation,)  # and pb_set_slot (below)

    def __init__(self, fix_id, group, bit, opts):
        super().__init__(fix_id, group, bit)
        self.o = opts
        self.sc = Values(np.zeros(SIZE))
        self._checked = False

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        if len(args) < 2:
            raise MdgpuError(ILLEGAL)
        o = {"pcouple": NONE, "p_start": [0.0] * 3, "p_stop": [0.0] * 3, "p_period": [0.0] * 3,
             "p_flag": [0, 0, 0], "bulk": 10.0, "allremap": True, "z_keyword": False, "iso_aniso": False}
        k, n = 0, len(args)
        while k < n:
            key = args[k]
            if key in ("iso", "aniso", "x", "y", "z"):
                if k + 4 > n:
                    raise MdgpuError(ILLEGAL)
                vals = [parse.finite(a, f"fix press/berendsen {key} argument") for a in args[k + 1:k + 4]]
                dims = range(3) if key in ("iso", "aniso") else ("xyz".index(key),)
                for d in dims:
                    o["p_start"][d], o["p_stop"][d], o["p_period"][d] = vals
                    o["p_flag"][d] = 1
                if key in ("iso", "aniso"):
                    o["pcouple"] = XYZ if key == "iso" else NONE
                    o["iso_aniso"] = True
                o["z_keyword"] = o["z_keyword"] or key == "z"
                k += 4
            elif key == "couple":
                if k + 2 > n or args[k + 1] not in COUPLES:
                    raise MdgpuError(ILLEGAL)
                o["pcouple"] = COUPLES[args[k + 1]]
                k += 2
            elif key == "modulus":
                if k + 2 > n:
                    raise MdgpuError(ILLEGAL)
                o["bulk"] = parse.finite(args[k + 1], "modulus")
                if o["bulk"] <= 0.0:
                    raise MdgpuError(ILLEGAL)
                k += 2
            elif key == "dilate":
                if k + 2 > n or args[k + 1] not in ("all", "partial"):
                    raise MdgpuError(ILLEGAL)
                o["allremap"] = args[k + 1] == "all"
                k += 2
            else:
                raise MdgpuError(ILLEGAL)
        return cls(fix_id, group, bit, o)

    def box_params(self):
        """The box parameters (x y z yz xz xy) the barostat changes (LAMMPS's box_change)."""
        return tuple(bool(f) for f in self.o["p_flag"][:3]) + (False, False, False)

    def at_definition(self, sim, spacing=None):
        """LAMMPS's checks at the fix command (dimension, couple consistency, periodicity)."""
        o = self.o
        box = sim.state.box
        dim = box.dimension
        pf, ps, pe, pp, pc = o["p_flag"], o["p_start"], o["p_stop"], o["p_period"], o["pcouple"]
        if dim == 2 and o["z_keyword"]:
            raise MdgpuError("Invalid fix press/berendsen for a 2d simulation")
        if dim == 2 and o["iso_aniso"]:
            # iso and aniso control x and y only in 2-D
            ps[2] = pe[2] = pp[2] = 0.0
            pf[2] = 0
        if dim == 2 and (pf[2] or pc in (YZ, XZ)):
            raise MdgpuError("Invalid fix press/berendsen for a 2d simulation")
        bad = "Invalid fix press/berendsen pressure settings"
        if (pc == XYZ and (not pf[0] or not pf[1])) or (pc == XYZ and dim == 3 and not pf[2]) \
                or (pc == XY and (not pf[0] or not pf[1])) or (pc == YZ and (not pf[1] or not pf[2])) \
                or (pc == XZ and (not pf[0] or not pf[2])):
            raise MdgpuError(bad)
        for d in range(3):
            if pf[d] and not box.periodic[d]:
                raise MdgpuError("Cannot use fix press/berendsen on a non-periodic dimension")

        def differ(a, b):
            return ps[a] != ps[b] or pe[a] != pe[b] or pp[a] != pp[b]
        if (pc == XYZ and dim == 3 and (differ(0, 1) or differ(0, 2))) or (pc == XYZ and dim == 2 and differ(0, 1)) \
                or (pc == XY and differ(0, 1)) or (pc == YZ and differ(1, 2)) or (pc == XZ and differ(0, 2)):
            raise MdgpuError(bad)
        if any(pf[d] and pp[d] <= 0.0 for d in range(3)):
            raise MdgpuError("Fix press/berendsen damping parameters must be > 0.0")
        self.pstyle = ISO if (pc == XYZ or (dim == 2 and pc == XY)) else ANISO
        self._checked = True

    def modify_temp(self, sim, cid):
        raise NotSupportedError("fix_modify temp of fix press/berendsen is not supported by mdgpu")

    def demand_at(self, sim, step):
        return Demand(virial=True)  # the barostat reads the pressure on every step

    def setup(self, sim):
        st = sim.state
        if st.box.triclinic:
            raise MdgpuError("Cannot use fix press/berendsen with triclinic box")
        if not self._checked:
            self.at_definition(sim)
        for f in sim.fixes:
            flags = getattr(f, "dimflag", None)
            if f.style == "deform" and flags is not None and any(self.o["p_flag"][d] and flags[d] for d in range(3)):
                raise MdgpuError("Cannot use fix press/berendsen and fix deform on same component of stress tensor")
        _, dof, tfactor = group_dof(sim, 1)  # the fix's temperature compute is group all
        u, o = sim.units, self.o
        s = np.zeros(SIZE)
        s[DIM], s[PSTYLE], s[PCOUPLE] = st.box.dimension, self.pstyle, o["pcouple"]
        s[PFLAG:PFLAG + 3] = o["p_flag"]
        s[PSTART:PSTART + 3] = o["p_start"]
        s[PSTOP:PSTOP + 3] = o["p_stop"]
        s[PPERIOD:PPERIOD + 3] = o["p_period"]
        s[DT], s[BULK], s[TFACTOR], s[DOF] = sim.dt, o["bulk"], tfactor, dof
        s[BOLTZ], s[NKTV2P], s[MVV2E] = u.boltz, u.nktv2p, u.mvv2e
        s[PTAIL] = float(getattr(sim.tables, "ptail", 0.0))
        s[BOXLO:BOXLO + 3] = [float(c) for c in st.box.lo]
        s[BOXHI:BOXHI + 3] = [float(c) for c in st.box.hi]
        self.sc = sim.backend.scalars(s)
        self.dilate_bit = 1 if o["allremap"] else self.bit
        self.dims = tuple(bool(f) for f in o["p_flag"])

    # --- another fix's box change (fix deform on the dimensions the barostat leaves) ----------
    def takes_box(self, sim):
        """Whether fix deform's change goes through this barostat's box (take_box): once set
        up; its dilation reads the volume of its own copy, and on cuda the device box is the
        barostat's between syncs (the host's lengths lag it)."""
        return getattr(self, "dims", None) is not None

    def take_box(self, sim, bit, lo, hi, tilt, which):
        """Fix deform's end_of_step: the dimensions ``which`` (x y z first) take ``lo``/``hi``
        in the barostat's box, the others keep its values, and the box becomes it with the
        atoms of group ``bit`` remapped (on cuda on the device: Backend.box_remap)."""
        be, st, sc = sim.backend, sim.state, self.sc
        pairs = []
        for i in range(3):
            if which[i]:
                pairs += [(BOXLO + i, float(lo[i])), (BOXHI + i, float(hi[i]))]
        if sc.on_host:
            for slot, value in pairs:
                sc.data[slot] = value
            be.box_set(st, bit, sc.data[BOXLO:BOXLO + 3].copy(), sc.data[BOXHI:BOXHI + 3].copy(), tilt)
            return
        for slot, value in pairs:  # one-thread launches: the box stays on the device
            be.scalar_program(pb_set_slot, sc, float(slot), value)
        be.box_remap(st, bit, sc, BOXLO)
        for i in range(3):  # the host box takes the deform's values (it owns them)
            if which[i]:
                st.box.lo[i], st.box.hi[i] = float(lo[i]), float(hi[i])

    def end_of_step(self, sim):
        be, st, sc = sim.backend, sim.state, self.sc
        if self.pstyle == ISO:
            be.group_reduce(st, 1, "mvv", sc, MVV)
        else:
            be.group_reduce(st, 1, "mvv6", sc, MVV6)
        be.virial_into(st, sc, VIR)
        delta = float(sim.step - sim.begin_step)
        if delta != 0.0:
            delta /= sim.end_step - sim.begin_step
        be.scalar_program(pb_dilation, sc, delta)
        be.box_dilate(st, self.dilate_bit, sc, BOXF, self.dims)


def pb_set_slot(s, slot, value):
    """s[slot] = value (take_box: fix deform's box value into the barostat's box)."""
    s[int(slot)] = value


FixPressBerendsen.programs = (pb_dilation, pb_set_slot)
