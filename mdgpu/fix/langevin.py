"""``fix ID GROUP langevin TSTART TSTOP DAMP SEED [zero yes|no]``: drag -m v / damp plus a
uniform random force of matching variance, added after the pair forces (LAMMPS's
gfactor1 = -m / damp / ftm2v, gfactor2 = sqrt(m) sqrt(24 boltz / damp / dt / mvv2e) / ftm2v).

The random numbers are LAMMPS's RanMars stream with the same seed, three per group atom in
the order LAMMPS stores the atoms (``sim.stream_order()``), so both engines give the same
atom the same kick. The generator state, the per-type factors and an atom id -> stream slot
table live on the backend; on cuda the stream is drawn on the device and atoms find their
numbers through the id table (ids travel with atoms when the device reorders storage), so a
step uploads nothing unless the stream order itself changed.

With ``fix_modify ID temp CID`` of a compute with a velocity bias, the compute gives every
atom's bias b (``langevin_bias``: host N x 3, or a device buffer for temp/partial, temp/com
and temp/deform on cuda); the drag acts on v - b, a component whose v - b is exactly 0 gets no
random force (how temp/partial and temp/region mask components), and v is rewritten as
(v - b) + b, LAMMPS's remove_bias / restore_bias around each atom. The draw is unchanged.
"""
from __future__ import annotations

import math

import numpy as np

from .. import parse
from ..backends.base import Values
from ..errors import MdgpuError, NotSupportedError
from ..random_mars import RanMars
from ..styles import fix_style
from .base import Fix, ramp_target


@fix_style("langevin")
class FixLangevin(Fix):
    conserves_energy = False

    def __init__(self, fix_id, group, bit, t_start, t_stop, damp, seed, zero=False):
        super().__init__(fix_id, group, bit)
        if t_start < 0.0 or t_stop < 0.0:
            raise MdgpuError("target temperatures must not be negative")
        if damp <= 0.0:
            raise MdgpuError("damp must be positive")
        self.t_start, self.t_stop, self.t_period = t_start, t_stop, damp
        self.rng = Values(RanMars(seed).vec)  # advances on the backend; persists across runs
        self.zero = zero
        self._stream_ids = None

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        usage = "fix ID GROUP langevin TSTART TSTOP DAMP SEED [zero yes|no]"
        parse.check_args(args, 4, usage)
        t0, t1, damp = (parse.finite(a, "temperature or damping time") for a in args[0:3])
        seed = parse.integer(args[3], "random seed")
        kw = parse.keywords(args[4:], {"zero": 1, "tally": 1, "gjf": 1, "angmom": 1, "omega": 1, "scale": 2},
                            usage)
        for key in ("tally", "gjf", "angmom", "omega", "scale"):
            if key in kw and not (key != "scale" and kw[key][0] == "no"):
                raise NotSupportedError(f"fix langevin keyword {key} is not supported by mdgpu")
        zero = parse.yesno(kw["zero"][0], "zero") if "zero" in kw else False
        return cls(fix_id, group, bit, t0, t1, damp, seed, zero=zero)

    def modify_temp(self, sim, cid):
        """fix_modify ID temp CID: LAMMPS uses the compute only for its bias (and tally, not
        modelled), so a compute without bias changes nothing; with one (temp/partial, com,
        region, deform, ramp, profile) the bias is removed from v before the drag and the
        random force (a component whose thermal velocity is 0 gets no kick) and restored
        after, as FixLangevin's BIAS path."""
        from . import _temp_compute as tc
        tc.modify_temp(self, sim, cid, "Could not find fix_modify temperature compute ID: {id}",
                       "Fix_modify temperature compute {id} does not compute temperature",
                       "Group for fix_modify temp != fix group", lambda c: c.bit != self.bit)

    def setup(self, sim):
        from . import _temp_compute as tc
        comp = tc.temperature(self, sim)
        self.bias = comp if comp is not None and comp.tempbias else None
        be, st, u = sim.backend, sim.state, sim.units
        mass = st.mass
        g1 = np.zeros(len(mass))
        g2 = np.zeros(len(mass))
        for t in range(1, len(mass)):
            if mass[t] > 0.0:
                g1[t] = -mass[t] / self.t_period / u.ftm2v
                g2[t] = math.sqrt(mass[t]) * math.sqrt(24.0 * u.boltz / self.t_period / sim.dt / u.mvv2e) / u.ftm2v
        self.gfactor1, self.gfactor2 = be.scalars(g1), be.scalars(g2)
        self.rng = be.scalars(self.rng.values())
        self._stream_ids = None
        self.post_force(sim)

    def _refresh_slots(self, sim):
        """The id -> slot table, rebuilt (and uploaded) only when the stream order changed."""
        st = sim.state
        order = sim.stream_order()
        ids = st.ids[order[st.in_group(self.bit)[order]]]
        if self._stream_ids is not None and np.array_equal(ids, self._stream_ids):
            return
        table = np.full(int(st.ids.max()) + 1 if st.natoms else 1, -1, dtype=np.int32)
        table[ids] = np.arange(len(ids), dtype=np.int32)
        self.slots = sim.backend.scalars(table, dtype=np.int32)
        self._stream_ids = ids

    def post_force(self, sim):
        self._refresh_slots(sim)
        tsqrt = math.sqrt(ramp_target(sim, self.t_start, self.t_stop))
        bias = None if self.bias is None else self.bias.langevin_bias(sim)
        sim.backend.group_langevin(sim.state, self.bit, self.rng, self.slots, len(self._stream_ids),
                                   self.gfactor1, self.gfactor2, tsqrt, self.zero, bias=bias)

    def segment_ops(self, sim):
        """Its compiled path in a cpu run segment (mdgpu/backends/cpu/segments.py): the draw
        and the forces of group_langevin, with the atoms in stream order as it orders them
        (storage order does not change inside a segment: sorts and lost atoms end one);
        None with a biased temperature compute, whose bias has no compiled path."""
        if getattr(self, "bias", None) is not None:
            return None
        self._refresh_slots(sim)
        st = sim.state
        k = self.slots.data[st.ids] if st.natoms else np.zeros(0, dtype=np.int32)
        member = np.flatnonzero(k >= 0)
        order = member[np.argsort(k[member], kind="stable")]
        return [("post_force", "langevin", self.bit, (self.rng, self.gfactor1, self.gfactor2, order, k[order],
                                                      len(self._stream_ids), self.t_start, self.t_stop, self.zero))]
