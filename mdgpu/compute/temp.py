"""``compute ID GROUP temp``: the group's temperature T = mvv2e sum m v^2 / (dof kB) and its
kinetic-energy tensor sum m v_a v_b mvv2e (xx yy zz xy xz yz), as LAMMPS's compute temp; the
base of every temperature compute (thermostats and ``velocity`` use them through it).

dof = dim N_group - extra_dof (compute_modify extra/dof, default dim), fixed at each run's
set-up unless ``dynamic/dof yes``. The sums are reduced on the backend (group_reduce) into a
float64 scalar array; only ``compute_scalar`` / ``compute_vector`` read it back, so on cuda a
thermostat that uses the compute every step moves nothing to the host.

A thermostat that is given the compute (``fix_modify ID temp``) reserves ``SCRATCH`` slots of
its own scalar array at ``base``: :meth:`TempCompute.temperature_into` leaves the temperature
at sc[base] (the kinetic sum with the bias removed times tfactor) and, for biased computes, the bias
the velocity scaling :meth:`TempCompute.scale_v` removes and restores (LAMMPS's
remove_bias/restore_bias around the scaling: v = bias + factor (v - bias)).
"""
from __future__ import annotations

import numpy as np

from ..backends.base import Values
from ..errors import MdgpuError
from ..styles import compute_style
from .base import Compute

# Slots a temperature compute may use in a scalar array, from ``base``: the kinetic sum
# (base), then the compute's own work values (mass, vcm, KE tensor, -vcm, scale factors).
SCRATCH = 18
KE_TENSOR = 1  # base + 1 .. base + 6: the (bias-removed) tensor sum m v_a v_b of the last reduction


_HOST = None


def host_ops():
    """Group primitives on the host arrays (for evaluations between runs, when a device
    backend's copy may be stale and the host state is the current one)."""
    global _HOST
    if _HOST is None:
        from ..backends.host_groups import HostGroupOps
        _HOST = HostGroupOps()
    return _HOST


def live_ops(comp, sim):
    """(primitives, scalar array) a compute evaluates with: the backend's during a run (its
    array from ``init``), the host's between runs (``sim._computes_live`` false) or before
    the compute was first set up."""
    sc = getattr(comp, "sc", None)
    if sc is not None and getattr(sim, "_computes_live", True):
        return sim.backend, sc
    return host_ops(), Values(np.zeros(SCRATCH))


def copy_slot(s, src, dst):
    """s[dst] = s[src] (scalar program: moves a reduced value to where a fix's program reads it)."""
    s[int(dst)] = s[int(src)]


def scale_slot(s, slot, factor):
    """s[slot] *= factor (scalar program: the kinetic sum times tfactor is the temperature)."""
    s[int(slot)] *= factor


def sum_tensor_diagonal(s, base, flags):
    """s[base] = the flagged diagonal entries of the tensor at s[base+1:base+4] summed
    (flags: bit 0 x, bit 1 y, bit 2 z)."""
    b = int(base)
    f = int(flags)
    total = 0.0
    if f & 1:
        total += s[b + KE_TENSOR]
    if f & 2:
        total += s[b + KE_TENSOR + 1]
    if f & 4:
        total += s[b + KE_TENSOR + 2]
    s[b] = total


class TempCompute(Compute):
    """What every temperature compute shares: dof bookkeeping (extra/dof, dynamic/dof), the
    scalar (T) and vector (KE tensor) through :meth:`kinetic_into` / :meth:`tensor_into`."""

    scalar_flag = True
    vector_flag = True
    size_vector = 6
    extscalar = False
    extvector = True
    tempflag = True
    # reduced on the backend (or copies what it needs itself): fix ave/* need not sync for it
    reads_host_state = False
    #: scalar programs run on the backend (compiled for the device by the PTX test)
    programs = (copy_slot, scale_slot, sum_tensor_diagonal)

    def __init__(self, compute_id, group="all", bit=1):
        super().__init__(compute_id, group, bit)
        self.extra_dof = None  # None: the dimension (LAMMPS's default), resolved at init
        self.dynamic = False
        self.dof = 0.0
        self.tfactor = 0.0
        self.natoms_temp = 0
        self.sc = None

    @classmethod
    def from_args(cls, compute_id, group, bit, args, sim):
        if args:
            raise MdgpuError(f"Illegal compute {cls.style} command")
        return cls(compute_id, group, bit)

    def modify(self, key, value):
        """compute_modify extra/dof N | dynamic/dof yes|no (set by the front end)."""
        setattr(self, {"extra/dof": "extra_dof", "dynamic/dof": "dynamic"}[key], value)

    def init(self, sim):
        self.sc = sim.backend.scalars(np.zeros(SCRATCH))
        self.dof_compute(sim)

    def _extra(self, sim):
        return sim.dimension if self.extra_dof is None else self.extra_dof

    def dof_compute(self, sim):
        """LAMMPS's dof_compute: dof = dim N - extra_dof; tfactor = mvv2e / (dof kB)."""
        self.natoms_temp = int(sim.state.in_group(self.bit).sum())
        self._set_dof(sim, sim.dimension * self.natoms_temp - self._extra(sim))

    @property
    def dof_changes(self):
        """True when the dof may change from one evaluation to the next (a thermostat then
        takes it with every temperature, as LAMMPS's do)."""
        return self.dynamic

    def _set_dof(self, sim, dof):
        self.dof = dof
        u = sim.units
        self.tfactor = u.mvv2e / (dof * u.boltz) if dof > 0 else 0.0

    def _check_dof(self):
        if self.dof < 0 and self.natoms_temp > 0:
            raise MdgpuError("Temperature compute degrees of freedom < 0")

    # --- on the backend ---------------------------------------------------------------------
    def kinetic_into(self, sim, sc, base, be=None):
        """sc[base] = sum m v^2 of the group with the bias removed (mass velocity^2 units)."""
        (be or sim.backend).group_reduce(sim.state, self.bit, "mvv", sc, base)

    def temperature_into(self, sim, sc, base, be=None):
        """sc[base] = the temperature (temperature units), on the backend; the rest of the
        SCRATCH slots from ``base`` hold the bias until :meth:`scale_v`."""
        be = be or sim.backend
        if self.dynamic:
            self.dof_compute(sim)
        self._check_dof()
        self.kinetic_into(sim, sc, base, be)
        be.scalar_program(scale_slot, sc, base, self.tfactor)

    def tensor_into(self, sim, sc, base, be=None):
        """sc[base+1 : base+7] = sum m v_a v_b with the bias removed."""
        (be or sim.backend).group_reduce(sim.state, self.bit, "ke_tensor", sc, base + KE_TENSOR)

    def tensor_weights(self):
        """Per-component factors applied to the reduced tensor (temp/partial's flags)."""
        return np.ones(6)

    def scale_v(self, sim, bit, sc, factor_slot, base, be=None):
        """v *= sc[factor_slot] for the atoms of group ``bit``, with this compute's bias
        removed before and restored after (the bias of the last :meth:`kinetic_into` at
        ``base``)."""
        (be or sim.backend).group_scale_v(sim.state, bit, sc, factor_slot)

    # --- what consumers read ----------------------------------------------------------------
    def compute_scalar(self, sim):
        if self.dynamic or self.sc is None:
            self.dof_compute(sim)
        self._check_dof()
        be, sc = live_ops(self, sim)
        self.kinetic_into(sim, sc, 0, be)
        return float(sc.values()[0]) * self.tfactor

    def compute_vector(self, sim):
        if self.dynamic or self.sc is None:
            self.dof_compute(sim)
        be, sc = live_ops(self, sim)
        self.tensor_into(sim, sc, 0, be)
        # + 0.0: a component weighted out is +0 as LAMMPS's sum from 0 gives, not -0
        t = np.array(sc.values()[KE_TENSOR:KE_TENSOR + 6], dtype=np.float64) * self.tensor_weights() + 0.0
        return t * sim.units.mvv2e


@compute_style("temp")
class ComputeTemp(TempCompute):
    pass
