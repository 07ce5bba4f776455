"""fix balance: LAMMPS's dynamic load balancing, on one process. Nothing moves between
processes; what stays is LAMMPS's schedule (a forced reneighbouring every ``Nevery`` steps,
a check at each run's set-up), the weights (``weight store`` writes them to a fix
property/atom d_name) and the outputs: scalar = imbalance factor after the last rebalance
(1, or 0 before any), vector = (maximal load per process, iterations of the last shift,
imbalance factor before the last rebalance)."""
from __future__ import annotations

from ..errors import MdgpuError
from ..parse import integer, number
from ..styles import fix_style
from ._balance_weights import BalanceWeights, check_shift, imbalance
from .base import Fix


@fix_style("balance")
class FixBalance(Fix):
    scalar_flag = True
    vector_flag = True
    size_vector = 3
    global_freq = 1
    # LAMMPS marks it BOX_CHANGE_DOMAIN (sub-domains move): thermo one then adds Volume
    box_change = True

    def __init__(self, fix_id, group, bit, nevery, thresh, style, bstr, rest):
        super().__init__(fix_id, group, bit)
        self.nevery, self.thresh, self.lbstyle, self.bstr, self.rest = nevery, thresh, style, bstr, rest
        self.next_reneighbor = -1
        self.lastbalance = -1
        self.itercount = 0
        self.imbfinal = self.imbprev = self.maxload = 0.0

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        if len(args) < 3:
            raise MdgpuError("Illegal fix balance command: missing argument(s)")
        nevery = integer(args[0])
        if nevery < 0:
            raise MdgpuError(f"Illegal fix balance nevery value {nevery}")
        thresh = number(args[1])
        style, bstr, k = args[2], "", 3
        if style == "shift":
            if len(args) < 6:
                raise MdgpuError("Illegal fix balance shift command: missing argument(s)")
            bstr = args[3]
            niter = integer(args[4])
            if niter <= 0:
                raise MdgpuError(f"Illegal fix balance shift niter argument {niter}")
            stop = number(args[5])
            if stop < 1.0:
                raise MdgpuError(f"Illegal fix balance stop threshold argument {args[5]}")
            k = 6
        elif style != "rcb":
            raise MdgpuError(f"Unknown fix balance style {style}")
        return cls(fix_id, group, bit, nevery, thresh, style, bstr, args[k:])

    def at_definition(self, sim, spacing=None):
        if self.lbstyle == "shift":
            check_shift(self.bstr, sim.state.box.dimension, "Fix balance")
        elif getattr(sim, "comm_style", "brick") == "brick":
            raise MdgpuError("Fix balance rcb cannot be used with comm_style brick")
        self.weights = BalanceWeights.parse(self.rest, sim, sim.variables)
        if self.weights.uses_var and self.nevery == 0:
            raise MdgpuError("Fix balance nevery = 0 cannot be used with weight var")

    def _balance(self, sim):
        if sim.step == self.lastbalance:  # never twice at one step (LAMMPS's guard)
            return
        self.lastbalance = sim.step
        imbnow, self.maxload = imbalance(self.weights.compute(sim, sim.variables))
        if imbnow > self.thresh:
            self.imbprev = imbnow
            # one pass per dimension: LAMMPS's fix gives its shift the fix's threshold as the
            # stop threshold, so (1 > thresh here) every dimension is passed
            if self.lbstyle == "shift":
                self.itercount = len(self.bstr) if sim.state.natoms else 0
            self.imbfinal = 1.0  # what the one process holds after any rebalance
        if self.nevery:
            self.next_reneighbor = (sim.step // self.nevery) * self.nevery + self.nevery

    def setup_pre_exchange(self, sim):
        """At each run's set-up, before its neighbour build (LAMMPS's setup_pre_exchange)."""
        self.weights.init(True)
        self._balance(sim)

    def pre_exchange(self, sim):
        if self.nevery and sim.step < self.next_reneighbor:
            return
        self._balance(sim)

    def compute_scalar(self, sim=None):
        return self.imbfinal

    def compute_vector(self, i, sim=None):
        return (self.maxload, float(self.itercount), self.imbprev)[i]
