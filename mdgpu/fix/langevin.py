"""``fix ID GROUP langevin TSTART TSTOP DAMP SEED [zero yes|no] [scale TYPE RATIO] [tally yes|no]
[gjf no|vhalf|vfull]``: drag -m v / damp plus a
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

``scale`` divides a type's damping time by RATIO (gfactor1 / ratio, gfactor2 / sqrt(ratio)).
``tally yes``: the thermostat force of the step (flangevin) is kept and its work sum
flangevin . v dt accumulated at end_of_step, so f_ID, ecouple and econserve are LAMMPS's
(whose compute_scalar also restarts the sum when it is read at a run's first step). With a
bias compute the kept force is the biased drag plus the masked kick, and the work sum still
dots it with the whole v (LAMMPS's end_of_step removes no bias without gjf).
``gjf vhalf|vfull``: the Gronbech-Jensen-Farago scheme as LAMMPS runs it with fix nve after
it: gaussian kicks averaged over two steps, forces scaled by gjfa, the on-site velocity lv
kept per atom and swapped in at end_of_step (vhalf reports lv, vfull its full-step
estimate). These hooks (initial_integrate, end_of_step) exist only on a fix that uses them,
so plain langevin keeps its compiled and device paths (primitives: host_langevin.py,
backends/cuda/langevin_ext.py).
"""
from __future__ import annotations

import math

import numpy as np

from .. import parse
from ..backends.base import Values
from ..errors import MdgpuError, NotSupportedError
from ..random_mars import STATE_SIZE, RanMars
from ..styles import fix_style
from ._stream_slots import refresh_slots
from .base import Fix, ramp_target


@fix_style("langevin")
class FixLangevin(Fix):
    conserves_energy = False

    scalar_flag = extscalar = True  # f_ID: the tallied energy (0 without tally yes)

    def __init__(self, fix_id, group, bit, t_start, t_stop, damp, seed, zero=False, tally=False, gjf="no",
                 scale=None):
        super().__init__(fix_id, group, bit)
        if t_start < 0.0 or t_stop < 0.0:
            raise MdgpuError("target temperatures must not be negative")
        if damp <= 0.0:
            raise MdgpuError("damp must be positive")
        self.t_start, self.t_stop, self.t_period = t_start, t_stop, damp
        self.rng = Values(RanMars(seed).vec)  # advances on the backend; persists across runs
        self.zero = zero
        self._stream_ids = None
        self._init_keywords(tally, gjf, scale or {})

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        usage = ("fix ID GROUP langevin TSTART TSTOP DAMP SEED [zero yes|no] [scale TYPE RATIO] [tally yes|no] "
                 "[gjf no|vhalf|vfull]")
        parse.check_args(args, 4, usage)
        t0, t1, damp = (parse.finite(a, "temperature or damping time") for a in args[0:3])
        seed = parse.integer(args[3], "random seed")
        kw, scale = _keywords(args[4:], usage)
        for key in ("angmom", "omega"):  # torques on finite-size particles; mdgpu's are points
            if key in kw and kw[key] != "no":
                raise NotSupportedError(f"fix langevin keyword {key} is not supported by mdgpu")
        zero = parse.logical(kw["zero"]) if "zero" in kw else False
        tally = parse.logical(kw["tally"]) if "tally" in kw else False
        gjf = kw.get("gjf", "no")
        if gjf not in ("no", "vhalf", "vfull"):
            raise MdgpuError("Illegal fix langevin command")
        return cls(fix_id, group, bit, t0, t1, damp, seed, zero=zero, tally=tally, gjf=gjf, scale=scale)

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
        # gjf's kicks are gaussian (variance 2 kT gamma / dt), plain langevin's uniform (24)
        width = 2.0 if self.gjf else 24.0
        for t in range(1, len(mass)):
            if mass[t] > 0.0:
                g1[t] = -mass[t] / self.t_period / u.ftm2v
                g2[t] = math.sqrt(mass[t]) * math.sqrt(width * u.boltz / self.t_period / sim.dt / u.mvv2e) / u.ftm2v
        self._scale_factors(g1, g2)
        self.gfactor1, self.gfactor2 = be.scalars(g1), be.scalars(g2)
        self.rng = be.scalars(self.rng.values())
        self._stream_ids = None
        if self.gjf or self.tally:
            self._setup_keywords(sim)
            return
        self.post_force(sim)

    def _refresh_slots(self, sim):
        """The id -> slot table (mdgpu.fix._stream_slots)."""
        refresh_slots(self, sim)

    def post_force(self, sim):
        self._refresh_slots(sim)
        tsqrt = math.sqrt(ramp_target(sim, self.t_start, self.t_stop))
        bias = None if self.bias is None else self.bias.langevin_bias(sim)
        if self.gjf or self.tally:  # (gjf with a bias compute is refused at set-up)
            self._post_force_keywords(sim, tsqrt, bias)
            return
        sim.backend.group_langevin(sim.state, self.bit, self.rng, self.slots, len(self._stream_ids),
                                   self.gfactor1, self.gfactor2, tsqrt, self.zero, bias=bias)

    def segment_ops(self, sim):
        """Its compiled path in a cpu run segment (mdgpu/backends/cpu/segments.py): the draw
        and the forces of group_langevin, with the atoms in stream order as it orders them
        (storage order does not change inside a segment: sorts and lost atoms end one).
        None with a biased temperature compute, whose bias has no compiled path, and with
        tally or gjf: those runs take the per-step path (an end_of_step every step would end
        each segment after one step anyway)."""
        if getattr(self, "bias", None) is not None or self.gjf or self.tally:
            return None
        self._refresh_slots(sim)
        st = sim.state
        k = self.slots.data[st.ids] if st.natoms else np.zeros(0, dtype=np.int32)
        member = np.flatnonzero(k >= 0)
        order = member[np.argsort(k[member], kind="stable")]
        return [("post_force", "langevin", self.bit, (self.rng, self.gfactor1, self.gfactor2, order, k[order],
                                                      len(self._stream_ids), self.t_start, self.t_stop, self.zero))]

    # --- scale, tally and gjf (LAMMPS's ratio, tallyflag, gjfflag/osflag) -----------------------
    def _init_keywords(self, tally, gjf, scale):
        self.tally, self.gjf, self.vfull, self.ratio = tally, gjf != "no", gjf == "vfull", dict(scale)
        self.conserves_energy = tally  # the tallied work makes econserve a conserved quantity
        self.esc = self._tables = None
        self._at_begin = self._reset = False
        if self.gjf:  # RanMars::gaussian's pending second deviate rides after the generator
            self.rng = Values(np.concatenate([self.rng.values()[:STATE_SIZE], np.zeros(2)]))
            self.initial_integrate = self._gjf_initial_integrate
        if self.gjf or self.tally:  # only such a fix has these per-step hooks (see the docstring)
            self.end_of_step = self._end_of_step_keywords

    def at_definition(self, sim, lattice_scale):
        """LAMMPS checks the scale types when the fix is defined."""
        ntypes = sim.state.ntypes if sim.state is not None else 0
        if any(not 1 <= t <= ntypes for t in self.ratio):
            raise MdgpuError("Illegal fix langevin command")

    def _scale_factors(self, g1, g2):
        with np.errstate(divide="ignore", invalid="ignore"):  # LAMMPS takes any ratio as given
            for t, r in self.ratio.items():
                if t < len(g1):
                    g1[t] *= 1.0 / np.float64(r)
                    g2[t] *= 1.0 / np.sqrt(np.float64(r))

    def _gjf_params(self, sim):
        h = sim.dt / 2.0 / self.t_period
        return (1.0 - h) / (1.0 + h), math.sqrt(1.0 + h)

    def _setup_keywords(self, sim):
        from . import _temp_compute as tc
        be, st = sim.backend, sim.state
        comp = tc.temperature(self, sim)
        if self.gjf and comp is not None and comp.tempbias:  # LAMMPS's GJF bias path: not modelled
            raise NotSupportedError("fix langevin gjf with a temperature compute that has a velocity bias is not "
                                    "supported by mdgpu")
        gjf = None
        if self.gjf:
            if self.t_period * 2 == sim.dt:
                raise MdgpuError("Fix langevin gjf cannot have t_period equal to dt/2")
            for fix in sim.fixes[:sim.fixes.index(self)]:
                if fix.style.startswith("nve"):
                    raise MdgpuError("Fix langevin gjf should come before fix nve")
            gjf = self._gjf = self._gjf_params(sim)
        else:
            self._gjf = None
        size = 3 * (int(st.ids.max()) + 1 if st.natoms else 1)
        old = self._tables or (None, None, None)
        self._tables = tuple(be.scalars(_grown(t, size)) for t in old)  # lv, franprev persist
        esc = np.array(self.esc.values(), dtype=np.float64) if self.esc is not None else np.zeros(4)
        if self._reset:  # read at the last run's first step and no step since (run 0): keep that restart
            esc[0], esc[1] = esc[2], esc[3]
        self.esc = be.scalars(esc)
        self._dt, self._dtf = sim.dt, sim.units.ftm2v * 0.5 * sim.dt
        if gjf:
            be.group_langevin_gjf_setup(st, self.bit, self._tables[0], self._dtf, *gjf, False)
        self.post_force(sim)
        if gjf:
            be.group_langevin_gjf_setup(st, self.bit, self._tables[0], self._dtf, *gjf, True)
        if self.tally:
            self._end(sim, "setup")
        self._at_begin, self._reset = sim.step == sim.begin_step, False

    def _post_force_keywords(self, sim, tsqrt, bias):
        kw = {} if bias is None else {"bias": bias}
        sim.backend.group_langevin_ext(sim.state, self.bit, self.rng, self.slots, len(self._stream_ids),
                                       self.gfactor1, self.gfactor2, tsqrt, self.zero, self._gjf, self._tables,
                                       self.tally or self.vfull, **kw)

    def _gjf_initial_integrate(self, sim):
        sim.backend.group_langevin_gjf_start(sim.state, self.bit, self._tables[0], self._gjf[0])

    def _end(self, sim, mode):
        sim.backend.group_langevin_end(sim.state, self.bit, self._tables, self.esc, self.tally, self._gjf,
                                       self.vfull, self._dt, self._dtf, self.t_period, mode)

    def _end_of_step_keywords(self, sim):
        self._end(sim, "reset" if self._reset else "step")
        self._at_begin = self._reset = False

    def ecouple(self):
        """LAMMPS's compute_scalar: minus the tallied work of the thermostat force, taken back
        half a step to the full step (energy units); 0 without tally. Read at a run's first
        step it restarts the sum there, as LAMMPS's does."""
        if not self.tally or self.esc is None:
            return 0.0
        s = self.esc.values()  # energy, last step's sum, reset energy, set-up's sum
        if self._at_begin:
            self._reset = True
            return float(-(s[2] - 0.5 * s[3] * self._dt))
        return float(-(s[0] - 0.5 * s[1] * self._dt))

    def compute_scalar(self, sim=None):
        return self.ecouple()


def _grown(values, size):
    """A per-id table's values padded with zeros to ``size`` (ids new since the last run)."""
    out = np.zeros(size)
    if values is not None:
        old = values.values()
        out[:min(size, len(old))] = old[:size]
    return out


def _keywords(args, usage):
    """The keyword values (last one wins) and the per-type ``scale`` ratios (repeatable)."""
    nvals = {"zero": 1, "tally": 1, "gjf": 1, "angmom": 1, "omega": 1, "scale": 2}
    kw, scale = {}, {}
    k = 0
    while k < len(args):
        key = args[k]
        if key not in nvals:
            raise MdgpuError(f"unknown keyword {key} (usage: {usage})")
        vals = args[k + 1:k + 1 + nvals[key]]
        if len(vals) != nvals[key]:
            raise MdgpuError("Illegal fix langevin command")
        if key == "scale":
            scale[parse.integer(vals[0], "type")] = parse.number(vals[1], "ratio")
        else:
            kw[key] = vals[0]
        k += 1 + nvals[key]
    return kw, scale
