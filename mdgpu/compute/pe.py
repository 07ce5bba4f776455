"""``compute ID all pe [pair bond angle dihedral improper kspace fix]``: potential energy
(energy units, extensive) as LAMMPS's compute pe: the pair energy of the step's force
evaluation plus the tail correction etail / V. mdgpu models atomic systems without kspace
energies; the ``fix`` term is the energy of the fixes given ``fix_modify ID energy yes``."""
from __future__ import annotations

from ..errors import MdgpuError
from ..styles import compute_style
from .base import Compute, Demand

KEYWORDS = ("pair", "bond", "angle", "dihedral", "improper", "kspace", "fix")


def step_result(sim):
    """The ForceResult of the current step's force evaluation (None before the first)."""
    return getattr(sim, "_last_result", None)


@compute_style("pe")
class ComputePE(Compute):
    scalar_flag = True
    extscalar = True
    peflag = True
    # reduced on the backend; the volume is the host box's (fix ave/* copy it when the device moves it)
    reads_host_state = False
    reads_host_box = True
    demand = Demand(energy=True)

    def __init__(self, compute_id, group="all", bit=1, pairflag=True):
        super().__init__(compute_id, group, bit)
        self.pairflag = pairflag

    @classmethod
    def from_args(cls, compute_id, group, bit, args, sim):
        if group != "all":
            raise MdgpuError("Compute pe must use group all")
        for a in args:
            if a not in KEYWORDS:
                raise MdgpuError(f"Unknown compute pe keyword {a}")
        self = cls(compute_id, group, bit, pairflag=not args or "pair" in args)
        self.fixflag = not args or "fix" in args
        return self

    def compute_scalar(self, sim):
        # fixes whose energy fix_modify energy yes put into pe (LAMMPS's energy_global)
        efix = 0.0
        if getattr(self, "fixflag", True):
            efix = sum(float(f.compute_scalar(sim)) for f in sim.fixes if getattr(f, "thermo_energy", False))
        if not self.pairflag:
            return efix
        res = step_result(sim)
        if res is None or res.energy is None:
            raise MdgpuError("Energy was not tallied on needed timestep")
        box = sim.state.box
        lx, ly, lz = (float(v) for v in box.lengths)
        return res.energy + sim.tables.etail / (lx * ly * lz) + efix
