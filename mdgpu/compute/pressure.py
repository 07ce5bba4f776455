"""``compute ID all pressure TEMP-ID [ke pair bond angle dihedral improper kspace fix virial]``:
the pressure scalar and tensor (pressure units, intensive) as LAMMPS's compute pressure:
P = (dof kB T + sum_d W_dd) / (dim V) nktv2p, P_ab = (K_ab + W_ab) / V nktv2p with K the
temperature compute's KE tensor and W the pair virial of the step (plus the tail correction
ptail / V on the diagonal). TEMP-ID NULL: virial only. Atomic systems: bond ... fix add 0."""
from __future__ import annotations

import numpy as np

from ..errors import MdgpuError, NotSupportedError
from ..styles import compute_style
from .base import Compute, Demand, NOTHING, find
from .pe import step_result

VIRIAL_KEYWORDS = ("pair", "bond", "angle", "dihedral", "improper", "kspace", "fix")


@compute_style("pressure")
class ComputePressure(Compute):
    scalar_flag = True
    vector_flag = True
    size_vector = 6
    extscalar = False
    extvector = False
    pressflag = True
    # reduced on the backend; the volume is the host box's (fix ave/* copy it when the device moves it)
    reads_host_state = False
    reads_host_box = True

    def __init__(self, compute_id, group, bit, temp_id, keflag=True, pairflag=True, fixflag=True):
        super().__init__(compute_id, group, bit)
        self.id_temp, self.keflag, self.pairflag, self.fixflag = temp_id, keflag, pairflag, fixflag
        self.temperature = None

    @property
    def demand(self):
        return Demand(virial=True) if self.pairflag else NOTHING

    @classmethod
    def from_args(cls, compute_id, group, bit, args, sim):
        if group != "all":
            raise MdgpuError("Compute pressure must use group all")
        if not args:
            raise MdgpuError("Illegal compute pressure command")
        temp_id = None if args[0] == "NULL" else args[0]
        if temp_id is not None:
            comp = getattr(sim, "computes", {}).get(temp_id)
            if comp is None:
                raise MdgpuError(f"Could not find compute pressure temperature ID {temp_id}")
            if not comp.tempflag:
                raise MdgpuError(f"Compute pressure temperature ID {temp_id} does not compute temperature")
        keflag = pairflag = fixflag = True
        if len(args) > 1:
            keflag = pairflag = fixflag = False
            for a in args[1:]:
                if a == "ke":
                    keflag = True
                elif a in VIRIAL_KEYWORDS or a == "virial":
                    pairflag = pairflag or a in ("pair", "virial")
                    fixflag = fixflag or a in ("fix", "virial")
                elif a == "pair/hybrid":
                    raise NotSupportedError("compute pressure keyword pair/hybrid is not supported by mdgpu")
                else:
                    raise MdgpuError(f"Unknown compute pressure keyword {a}")
        if keflag and temp_id is None:
            raise MdgpuError("Compute pressure requires temperature ID to include kinetic energy")
        return cls(compute_id, group, bit, temp_id, keflag, pairflag, fixflag)

    def reset_extra_compute_fix(self, temp_id):
        """thermo_modify temp / fix_modify temp: use another temperature compute."""
        self.id_temp = temp_id

    def init(self, sim):
        self.temperature = None
        if self.keflag:
            try:
                self.temperature = find(sim, self.id_temp)
            except MdgpuError:
                raise MdgpuError(f"Could not find compute pressure temperature ID {self.id_temp}") from None

    def _temperature(self, sim):
        if self.temperature is None or self.temperature.id != self.id_temp:
            self.temperature = find(sim, self.id_temp)
        return self.temperature

    def _virial(self, sim, ndiag):
        """The pair virial of the step, plus the virial of the fixes given fix_modify virial yes
        (LAMMPS's order: pair, then fixes), with the tail correction on ``ndiag`` diagonal
        entries."""
        w = np.zeros(6)
        if self.pairflag:
            res = step_result(sim)
            if res is None or res.virial is None:
                raise MdgpuError("Virial was not tallied on needed timestep")
            w += res.virial
        if getattr(self, "fixflag", True):
            for fix in sim.fixes:
                if getattr(fix, "thermo_virial", False):
                    w += fix.virial(sim)
        if not self.pairflag:
            return w
        ptail = sim.tables.ptail
        if ptail:
            inv_volume = 1.0 / self._volume(sim)
            for i in range(ndiag):
                w[i] += ptail * inv_volume
        return w

    @staticmethod
    def _volume(sim):
        box = sim.state.box
        lx, ly, lz = (float(v) for v in box.lengths)
        return lx * ly if sim.dimension == 2 else lx * ly * lz

    def compute_scalar(self, sim):
        dim = sim.dimension
        u = sim.units
        inv_volume = 1.0 / self._volume(sim)
        w = self._virial(sim, dim)
        if self.keflag:
            temp = self._temperature(sim)
            t = temp.scalar(sim)
            if dim == 3:
                return (temp.dof * u.boltz * t + w[0] + w[1] + w[2]) / 3.0 * inv_volume * u.nktv2p
            return (temp.dof * u.boltz * t + w[0] + w[1]) / 2.0 * inv_volume * u.nktv2p
        if dim == 3:
            return (w[0] + w[1] + w[2]) / 3.0 * inv_volume * u.nktv2p
        return (w[0] + w[1]) / 2.0 * inv_volume * u.nktv2p

    def compute_vector(self, sim):
        dim = sim.dimension
        u = sim.units
        inv_volume = 1.0 / self._volume(sim)
        w = self._virial(sim, dim)
        ke = self._temperature(sim).vector(sim) if self.keflag else np.zeros(6)
        out = np.zeros(6)
        comps = range(6) if dim == 3 else (0, 1, 3)
        for i in comps:
            out[i] = (ke[i] + w[i]) * inv_volume * u.nktv2p
        return out
