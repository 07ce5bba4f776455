"""Compiled run segments of the cpu backend: the steps between two steps where Python must act
run inside ONE compiled call, so the run loop is entered once per segment, not once per step.

A segment step is LAMMPS's Verlet step with no output: the fixes' initial-integrate ops, the
neighbour decision (every/delay/check with the displacement test) and, when due, the
neighbour build (segment_build.py: wrap, images, cells, half list), the ghost update, the
force-only pair driver, the buffer reduction, the finiteness probe, the post-force and
final-integrate ops. It is the per-step path's arithmetic in the same order, run by copies of
the same kernels, so its results are the same bits.

Where Python must act the segment ends BEFORE that step (planned in :meth:`Segments.plan`): a
thermo step, the run's last step, a callback step, a fix's end_of_step step, a step a dump is
due or a fix/dump demands energy, virial or per-atom tallies. Data-dependent exits happen
inside a step: a rebuild that needs Python (a spatial sort due, a box with a non-periodic
face, a displacement near the blow-up limit, buffers too small: the step's initial integrate
and decision are done; the run loop resumes that step at the build) and a non-finite force
(the per-step path's error).

Fix plug-in: a fix offers ``segment_ops(sim)`` -> a list of ``(hook, primitive, bit, args)``
(hook: initial_integrate | post_force | final_integrate; primitive: one of PRIMITIVES, args
as listed there), or None when it has no compiled path in its current configuration. It is
asked again before every segment (its values and stream order as they are then); the
backend values it names are copied into one heap for the segment and back after it. A fix with a per-step hook and no
ops makes the run take the per-step path throughout; end_of_step only ends segments.

Layout: x, v, f (n, 3) float64 C order, types/mask int32, mass (ntypes + 1) float64; the op
table is int64 rows (hook, op, bit, NI - 3 arguments) plus NF float64 arguments per op. Precision: double and mixed
(whose integration is float64); single takes the per-step path.

numba cache: the segment is a closure over plain functions (copies of the kernels' Python
functions made jit-callable with register_jitable) and booleans, which pickle stably, so a
second process loads it from the cache.
"""
from __future__ import annotations

import functools
import os
import types as pytypes

import numba
import numpy as np
from numba import njit
from numba.extending import register_jitable

from ..base import ForceResult
from ... import random_mars
from . import cells, ghosts, integrate, pair_kernels, segment_build, segment_ops

#: module switch: False runs every step through the Python loop (benchmarks, tests);
#: MDGPU_SEGMENTS=0 in the environment sets it for a whole process (A/B child processes)
ENABLED = os.environ.get("MDGPU_SEGMENTS", "1") != "0"

HOOKS = {"initial_integrate": 0, "post_force": 1, "final_integrate": 2}
# Primitives a fix's ops may name (the backend's group primitives, not fix names):
#   nve_initial, nve_final        ()
#   set_f                         (dim, value)
#   scalar_program                (program, values, t_start, t_stop, b): program(values, ramp, b)
#   scale_v                       (values, slot): v *= values[slot]
#   reduce_mvv                    (values, slot): values[slot] = group sum m v^2
#   langevin                      (rng, gfactor1, gfactor2, order, kslot, nslots, t_start, t_stop, zero)
NVE_INITIAL, NVE_FINAL, SET_F, PROGRAM, SCALE_V, REDUCE_MVV, LANGEVIN = 1, 2, 3, 4, 5, 6, 7
PRIMITIVES = {"nve_initial": NVE_INITIAL, "nve_final": NVE_FINAL, "set_f": SET_F, "scalar_program": PROGRAM,
              "scale_v": SCALE_V, "reduce_mvv": REDUCE_MVV, "langevin": LANGEVIN}
# Per-step fix hooks a segment must reproduce (end_of_step and setup are not per step).
STEP_HOOKS = ("initial_integrate", "post_integrate", "post_force", "final_integrate")
# scalar programs one segment driver can call (slots of make_segment's ``programs``)
MAX_PROGRAMS = 3
NI, NF = 10, 4  # int and float columns of the op table

# REBUILD: the segment stopped at a rebuild it leaves to Python (a sort due, a box that is
# shrink-wrapped, a displacement near the blow-up limit); WRAPPED: the same after its own
# build wrapped the atoms and found its buffers too small (the Python build grows them).
DONE, REBUILD, NONFINITE, WRAPPED = 0, 1, 2, 3
# The backend methods a segment step stands in for.
PATCHABLE = ("initial_integrate", "final_integrate", "compute_forces", "moved_too_far", "group_set",
             "build_neighbors", "group_reduce", "group_scale_v", "group_langevin", "scalar_program")


def _copy(dispatcher, **opts):
    """A jit-callable copy of a kernel's Python function compiled with ``opts`` (its own
    options, ``parallel`` set by the caller): a distinct function object per variant."""
    f = dispatcher.py_func
    g = pytypes.FunctionType(f.__code__, f.__globals__, f.__name__, f.__defaults__, f.__closure__)
    g.__qualname__ = f.__qualname__
    base = {k: v for k, v in dispatcher.targetoptions.items() if k in ("fastmath", "error_model")}
    base.update(opts)
    register_jitable(**base)(g) if base else register_jitable(g)
    return g


def _copy_plain(f):
    """A jit-callable copy of a plain function (a fix's scalar program, the RanMars draw):
    registering the original itself would also change how other targets resolve it."""
    g = pytypes.FunctionType(f.__code__, f.__globals__, f.__name__, f.__defaults__, f.__closure__)
    g.__qualname__ = f.__qualname__
    register_jitable(g)
    return g


@register_jitable
def _no_program(s, a, b):
    """An unused program slot."""
    return None


def make_segment(one_type, multi_type, parallel, programs=()):
    """The cached segment driver (see _make_segment); one per distinct argument set however
    the arguments are spelled."""
    return _make_segment(one_type, multi_type, bool(parallel), tuple(programs))


@functools.lru_cache(None)
def _make_segment(one_type, multi_type, parallel, programs):
    """The segment driver for one pair style's force-only drivers (pair_kernels.kernels(...,
    False)); ``parallel``: the kernels' prange loops run on threads (False: one thread, no
    parfor launch per loop); ``programs``: the fixes' scalar programs (at most MAX_PROGRAMS,
    called by slot).

    seg(nsteps, step0, begin, end, x, v, f, image, types, mass, mask, ops, vals, heap, iheap, dtf, dtv,
        ago, every, delay, check, can_build, sort_at, xhold, trigger, limit_sq, box_lo, box_hi, L,
        periodic, image_periodic, cut, layers, gsrc, gimg, ng, xall_f, types_all_f, owner_f,
        cell_of_f, cell_atoms_f, xs_f, ts_f, os_f, rank_f, counts_b, fill_b, g_lo, g_size, g_nc,
        g_margin, g_dims, ncells, row_lo, row_hi, reach_x, cutneighsq, onetype, nbro, nbr, count,
        stride, bounds, p11, cutsq11, coeff, cutsq, fbuf, tmp, acc)
      -> (steps done, status, ago, ghost count, builds, dangerous builds)
    """
    P = bool(parallel)
    # The pair drivers stay parfors even on one thread: their float sums are reassociated
    # (fastmath), and a serial compile vectorises them differently (other bits). The other
    # kernels have no fastmath, so a serial compile gives their bits without a parfor launch.
    one = _copy(one_type, parallel=True)
    multi = _copy(multi_type, parallel=True)
    upd = _copy(ghosts.update_positions, parallel=P)
    red = _copy(pair_kernels.reduce_buffers, parallel=P)
    nvi = _copy(integrate.nve_initial, parallel=P)
    nvf = _copy(integrate.nve_final, parallel=P)
    nvig = _copy(integrate.nve_initial_group, parallel=P)
    nvfg = _copy(integrate.nve_final_group, parallel=P)
    moved = _copy(integrate.count_moved, parallel=P)
    build = segment_build.make_build(_copy, P)
    draw = _copy_plain(random_mars.ranmars_fill)
    progs = tuple(_copy_plain(p) for p in programs) + (_no_program,) * (MAX_PROGRAMS - len(programs))
    prog0, prog1, prog2 = progs
    rmp = segment_ops.ramp
    mvv = segment_ops.reduce_mvv
    scl = segment_ops.scale_v
    lgv = segment_ops.langevin_forces

    @register_jitable
    def apply(hook, step, begin, end, ops, vals, heap, iheap, x, v, f, types, mass, mask, dtf, dtv):
        for r in range(ops.shape[0]):
            if ops[r, 0] != hook:
                continue
            op = ops[r, 1]
            bit = ops[r, 2]
            if op == NVE_INITIAL:
                if bit == 1:
                    nvi(x, v, f, types, mass, dtf, dtv)
                else:
                    nvig(x, v, f, types, mass, dtf, dtv, mask, bit)
            elif op == NVE_FINAL:
                if bit == 1:
                    nvf(v, f, types, mass, dtf)
                else:
                    nvfg(v, f, types, mass, dtf, mask, bit)
            elif op == SET_F:
                d = ops[r, 3]
                val = vals[r, 0]
                for i in range(x.shape[0]):
                    if mask[i] & bit:
                        f[i, d] = val
            elif op == PROGRAM:
                s = heap[ops[r, 4]:ops[r, 4] + ops[r, 5]]
                a = rmp(step, begin, end, vals[r, 0], vals[r, 1])
                slot = ops[r, 3]
                if slot == 0:
                    prog0(s, a, vals[r, 2])
                elif slot == 1:
                    prog1(s, a, vals[r, 2])
                else:
                    prog2(s, a, vals[r, 2])
            elif op == SCALE_V:
                scl(v, mask, bit, heap[ops[r, 4]])
            elif op == REDUCE_MVV:
                heap[ops[r, 4]] = mvv(v, types, mass, mask, bit)
            elif op == LANGEVIN:
                o, cnt, ks, nsl = ops[r, 3], ops[r, 4], ops[r, 5], ops[r, 6]
                rng, g1, g2, scr = ops[r, 7], ops[r, 8], ops[r, 9], int(vals[r, 3])
                rnd = heap[scr:scr + 3 * nsl]
                draw(heap[rng:rng + 101], rnd, 3 * nsl)
                t = rmp(step, begin, end, vals[r, 0], vals[r, 1])
                lgv(v, f, types, iheap[o:o + cnt], iheap[ks:ks + cnt], rnd, heap[g1:], heap[g2:], np.sqrt(t),
                    vals[r, 2] != 0.0)

    @njit(cache=True)
    def seg(nsteps, step0, begin, end, x, v, f, image, types, mass, mask, ops, vals, heap, iheap, dtf, dtv,
            ago, every, delay, check, can_build, sort_at, xhold, trigger, limit_sq, box_lo, box_hi, L,
            periodic, image_periodic, cut, layers, gsrc, gimg, ng, xall_f, types_all_f, owner_f,
            cell_of_f, cell_atoms_f, xs_f, ts_f, os_f, rank_f, counts_b, fill_b, g_lo, g_size, g_nc,
            g_margin, g_dims, ncells, row_lo, row_hi, reach_x, cutneighsq, onetype, nbro, nbr, count,
            stride, bounds, p11, cutsq11, coeff, cutsq, fbuf, tmp, acc):
        # jit options are not in the cache key (the closure's cells are): P tells the
        # threaded and the serial variant apart there
        par = P  # noqa: F841
        n = x.shape[0]
        builds = 0
        dangerous = 0
        m = n + ng
        xall = xall_f[:3 * m].reshape((m, 3))
        types_all = types_all_f[:m]
        for k in range(nsteps):
            step = step0 + k + 1
            apply(0, step, begin, end, ops, vals, heap, iheap, x, v, f, types, mass, mask, dtf, dtv)
            # the run loop's _decide_rebuild, then its _rebuild where that needs no Python
            ago += 1
            if ago >= delay and ago % every == 0:
                due = not check
                if check and moved(x, xhold, trigger) > 0:
                    due = True
                    if ago == max(every, delay):
                        dangerous += 1
                if due:
                    if not can_build or step >= sort_at:
                        return k, REBUILD, ago, ng, builds, dangerous
                    r = build(x, image, types, xhold, limit_sq, box_lo, box_hi, L, periodic, image_periodic, cut,
                              layers, gsrc, gimg, xall_f, types_all_f, owner_f, cell_of_f, cell_atoms_f, xs_f,
                              ts_f, os_f, rank_f, counts_b, fill_b, g_lo, g_size, g_nc, g_margin, g_dims, ncells,
                              row_lo, row_hi, reach_x, cutneighsq, stride, nbr, nbro, count, bounds)
                    if r == segment_build.UNSAFE:
                        return k, REBUILD, ago, ng, builds, dangerous
                    if r == segment_build.OVERFLOW:
                        return k, WRAPPED, ago, ng, builds, dangerous
                    ng = r
                    m = n + ng
                    xall = xall_f[:3 * m].reshape((m, 3))
                    types_all = types_all_f[:m]
                    builds += 1
                    ago = 0
            upd(x, xall, gsrc[:ng], gimg[:ng], L)
            if onetype:
                one(xall, nbro, n, nbr, count, stride, bounds, p11, cutsq11, fbuf, tmp, acc)
            else:
                multi(xall, types_all, nbro, n, nbr, count, stride, bounds, coeff, cutsq, fbuf, acc)
            red(fbuf, f)
            for c in range(acc.shape[0]):
                if not np.isfinite(acc[c, 7]):
                    return k, NONFINITE, ago, ng, builds, dangerous
            apply(1, step, begin, end, ops, vals, heap, iheap, x, v, f, types, mass, mask, dtf, dtv)
            apply(2, step, begin, end, ops, vals, heap, iheap, x, v, f, types, mass, mask, dtf, dtv)
        return nsteps, DONE, ago, ng, builds, dangerous

    return seg


class OpTable:
    """The fixes' ops as arrays for one segment: ops int64 (rows, NI), vals float64 (rows, NF),
    the fixes' backend values concatenated into ``heap`` (float64) and ``iheap`` (int64),
    and the scalar programs by slot. ``store()`` writes the heap back after the segment."""

    def __init__(self):
        self.rows, self.vals = [], []
        self._heap, self._iheap, self._where, self.programs = [], [], {}, []
        self._nf = self._ni = 0

    def place(self, values):
        """Heap offset of a fix's Values (placed once; written back by store())."""
        key = id(values)
        if key not in self._where:
            self._where[key] = (self._nf, values)
            data = np.asarray(values.data, dtype=np.float64)
            self._heap.append(data)
            self._nf += len(data)
        return self._where[key][0]

    def scratch(self, size):
        off = self._nf
        self._heap.append(np.zeros(size))
        self._nf += size
        return off

    def ints(self, arr):
        off = self._ni
        self._iheap.append(np.asarray(arr, dtype=np.int64))
        self._ni += len(arr)
        return off

    def program(self, fn):
        if fn not in self.programs:
            self.programs.append(fn)
        return self.programs.index(fn)

    def add(self, hook, prim, bit, args):
        ints, flts = [0] * (NI - 3), [0.0] * NF
        code = PRIMITIVES[prim]
        if code == SET_F:
            ints[0], flts[0] = int(args[0]), float(args[1])
        elif code == PROGRAM:
            fn, values, t0, t1, b = args
            ints[0], ints[1], ints[2] = self.program(fn), self.place(values), len(values.data)
            flts[:3] = float(t0), float(t1), float(b)
        elif code in (SCALE_V, REDUCE_MVV):
            values, slot = args
            ints[1] = self.place(values) + int(slot)
        elif code == LANGEVIN:
            rng, g1, g2, order, kslot, nslots, t0, t1, zero = args
            ints[:7] = (self.ints(order), len(order), self.ints(kslot), int(nslots), self.place(rng),
                        self.place(g1), self.place(g2))
            flts[:] = float(t0), float(t1), float(bool(zero)), float(self.scratch(3 * int(nslots)))
        self.rows.append([HOOKS[hook], code, int(bit), *ints])
        self.vals.append(flts)

    def arrays(self):
        # stable sort by hook keeps the fixes' order within each hook (the per-step loop's order)
        order = sorted(range(len(self.rows)), key=lambda r: self.rows[r][0])
        ops = np.array([self.rows[r] for r in order], dtype=np.int64).reshape(-1, NI)
        vals = np.array([self.vals[r] for r in order], dtype=np.float64).reshape(-1, NF)
        self.heap = np.concatenate(self._heap) if self._heap else np.zeros(1)
        self.iheap = np.concatenate(self._iheap) if self._iheap else np.zeros(1, dtype=np.int64)
        return ops, vals

    def store(self):
        for off, values in self._where.values():
            values.data[:] = self.heap[off:off + len(values.data)]


def fix_ops(sim):
    """The op table of the run's fixes, in LAMMPS's hook order, or None when some fix has a
    per-step hook without a compiled path (or more scalar programs than a driver holds)."""
    table = OpTable()
    for fix in sim.fixes:
        offer = getattr(fix, "segment_ops", None)
        ops = offer(sim) if offer is not None else None
        if ops is None:
            if any(hasattr(fix, h) for h in STEP_HOOKS):
                return None
            continue
        hooks = {HOOKS[h] for h, *_ in ops}
        # every per-step hook the fix has must be described by its ops
        if any(hasattr(fix, h) and HOOKS.get(h, -1) not in hooks for h in STEP_HOOKS):
            return None
        for hook, prim, bit, args in ops:
            table.add(hook, prim, bit, args)
    if len(table.programs) > MAX_PROGRAMS:
        return None
    return table


class Segments:
    """Plans and runs the compiled segments of one run (made by CPUBackend.segment_runner)."""

    def __init__(self, sim, last_step, every, callback):
        self.sim, self.last_step = sim, last_step
        self.cb_every = every if callback is not None else 0
        self.thermo_every = sim.thermo_settings.every
        self.eos = [f.nevery for f in sim.fixes if hasattr(f, "end_of_step")]
        self.dumps = list(sim.dumps)
        self.demanders = list(sim._demanders)
        st, be = sim.state, sim.backend
        # The build runs inside a segment where the Python build would only bin and list: all
        # dimensions periodic (no shrink-wrap, no lost atoms). The box does not change during
        # a run that has segments, so its grid is fixed.
        self.can_build = bool(all(st.box.periodic))
        lo = np.asarray(st.box.lo, dtype=np.float64)
        L = np.ascontiguousarray(st.box.lengths, dtype=np.float64)
        cut = float(be.cutneigh_max)
        grid = cells.Grid(lo, L, np.full(3, cut))
        row_lo, row_hi = grid.half_stencil_rows()
        self.box = dict(
            box_lo=lo, box_hi=np.asarray(st.box.hi, dtype=np.float64), L=L,
            periodic=np.array([bool(p) for p in st.box.periodic], dtype=np.int64),
            image_periodic=np.array([bool(p) for p in st.box.image_periodic], dtype=np.int64), cut=cut,
            layers=np.array([int(np.ceil(cut / L[d])) for d in range(3)], dtype=np.int64),
            limit_sq=max(0.5 * float(L.min()), cut) ** 2, g_lo=lo, g_size=np.ascontiguousarray(grid.size),
            g_nc=grid.nc, g_margin=grid.margin, g_dims=grid.dims, ncells=grid.ncells, row_lo=row_lo,
            row_hi=row_hi, reach_x=int(grid.reach[0]))
        self.gsrc = np.zeros(0, dtype=np.int32)
        self.gimg = np.zeros((0, 3), dtype=np.int32)

    @classmethod
    def for_run(cls, sim, last_step, every, callback):
        """None where this run cannot use segments (its steps all take the per-step path)."""
        be, st = sim.backend, sim.state
        if not ENABLED or be.precision not in ("double", "mixed") or st.natoms == 0:
            return None
        # a triclinic box's ghosts are placed by its h matrix (ghosts.ghost_positions): per-step path
        if getattr(st.box, "changing", False) or getattr(st.box, "triclinic", False) \
                or getattr(be, "decides_rebuild_on_device", False):
            return None
        # A step method replaced on the instance (instrumentation, a test's probe) must be
        # called: the segment runs the class's kernels only.
        if any(name in vars(be) for name in PATCHABLE):
            return None
        if fix_ops(sim) is None:
            return None
        return cls(sim, last_step, every, callback)

    def plan(self, limit):
        """How many of the next ``limit`` steps need no Python: they end before the first step
        with output, a callback, an end_of_step, a dump due or a force demand."""
        sim = self.sim
        s0 = sim.step + 1
        end = min(s0 + limit, self.last_step)  # the last step prints thermo: never in a segment
        for e in (self.thermo_every, self.cb_every, *self.eos):
            if e > 0:
                end = min(end, (s0 + e - 1) // e * e)
        if self.dumps or self.demanders:
            for s in range(s0, end):
                if any(d.due(s) for d in self.dumps) or any(c.demand_at(sim, s) for c in self.demanders):
                    return s - s0
        return max(0, end - s0)

    def _buffers(self, n, ng):
        """The build's flat buffers (the backend's kept arrays, so the lists it builds are the
        ones the backend reads) and the ghost arrays, holding the current list's ghosts."""
        be = self.sim.backend
        arrays = be.bufs._arrays
        flat = {k: arrays[k] for k in ("xall", "types_all", "owner", "cell_of", "cell_atoms", "xs", "ts", "os",
                                       "rank", "cell_count", "cell_fill")}
        cap = flat["xall"].size // 3 - n
        if len(self.gsrc) < cap:
            self.gsrc = np.zeros(cap, dtype=np.int32)
            self.gimg = np.zeros((cap, 3), dtype=np.int32)
        if ng > len(self.gsrc):
            return None
        if not (len(be.src) and np.shares_memory(be.src, self.gsrc)):
            self.gsrc[:ng] = be.src
            self.gimg[:ng] = be.img
        if flat["cell_count"].size < self.box["ncells"] + 1 or flat["cell_fill"].size < self.box["ncells"]:
            return None
        return flat

    def _call(self, m):
        """(segment driver, its arguments, the op table) for ``m`` steps from the current
        state, or None when a fix lost its compiled path (a setting changed between runs)."""
        sim, be, st = self.sim, self.sim.backend, self.sim.state
        table = fix_ops(sim)
        if table is None:
            return None
        ops, vals = table.arrays()
        nb = sim.neighbor
        n, ng = st.natoms, len(be.src)
        flat = self._buffers(n, ng)
        can_build = self.can_build and flat is not None
        if flat is None:  # a build inside would not fit: leave every build to Python
            flat = {k: np.zeros(1, dtype=dt) for k, dt in (
                ("xall", np.float64), ("types_all", np.int32), ("owner", np.int32), ("cell_of", np.int64),
                ("cell_atoms", np.int32), ("xs", np.float64), ("ts", np.int32), ("os", np.int32),
                ("rank", np.int64), ("cell_count", np.int64), ("cell_fill", np.int64))}
            gsrc, gimg = np.ascontiguousarray(be.src), np.ascontiguousarray(be.img)
            flat["xall"] = be.xall.reshape(-1)
            flat["types_all"] = be.types_all
        else:
            gsrc, gimg = self.gsrc, self.gimg
        dtf = 0.5 * sim.dt * sim.units.ftm2v
        one_type, multi_type = be.drivers[False]
        seg = make_segment(one_type, multi_type, be.nthreads > 1, tuple(table.programs))
        half = 0.5 * nb.skin
        b = self.box
        sort_at = sim._next_sort if sim.sort_every > 0 else np.iinfo(np.int64).max
        args = (
            m, sim.step, sim.begin_step, sim.end_step, st.x, st.v, st.f, st.image, st.types, st.mass, st.mask,
            ops, vals, table.heap, table.iheap, dtf, float(sim.dt),
            sim._ago, nb.every, nb.delay, bool(nb.check), can_build, sort_at, be.xhold, half * half, b["limit_sq"],
            b["box_lo"], b["box_hi"], b["L"], b["periodic"], b["image_periodic"], b["cut"], b["layers"],
            gsrc, gimg, ng, flat["xall"], flat["types_all"], flat["owner"], flat["cell_of"], flat["cell_atoms"],
            flat["xs"], flat["ts"], flat["os"], flat["rank"], flat["cell_count"], flat["cell_fill"],
            b["g_lo"], b["g_size"], b["g_nc"], b["g_margin"], b["g_dims"], b["ncells"], b["row_lo"], b["row_hi"],
            b["reach_x"], be.cutneighsq, st.ntypes == 1, be._nbro, be._nbr, be._count, be.stride, be.bounds,
            be.p11, be.cutsq[1, 1], be.coeff, be.cutsq, be.fbuf, be.tmp, be.acc)
        return seg, args, table

    def warm_up(self):
        """Compile (or load from numba's cache) this run's segment driver before the Loop time."""
        call = self._call(1)
        if call is not None:
            seg, args, _ = call
            seg.compile(tuple(numba.typeof(a) for a in args))

    def advance(self, limit):
        """Run up to ``limit`` steps compiled; returns (steps completed, resumed): resumed
        means the next step's initial integrate and rebuild decision are done (rebuild due),
        so the run loop takes that step from the build on."""
        m = self.plan(limit)
        if m <= 0:
            return 0, False
        call = self._call(m)
        if call is None:
            return 0, False
        seg, args, table = call
        sim, be, st = self.sim, self.sim.backend, self.sim.state
        n = st.natoms
        done, status, ago, ng, builds, dangerous = seg(*args)
        table.store()
        if builds:
            # the backend's list is the one built last (views of its kept buffers)
            be.src, be.img = self.gsrc[:ng], self.gimg[:ng]
            bufs = be.bufs
            be.xall = bufs.get("xall", (n + ng, 3), np.float64)
            be.types_all = bufs.get("types_all", (n + ng,), np.int32)
            be.owner = bufs.get("owner", (n + ng,), np.int32)
            be._checked = False
        sim._ago = ago
        sim.step += done
        be.segment_steps = getattr(be, "segment_steps", 0) + done
        be.segment_builds = getattr(be, "segment_builds", 0) + builds
        sim.stats.force_evals += done
        sim.stats.builds += builds
        sim.stats.dangerous += dangerous
        if done:
            sim._last_result = sim.force_result = ForceResult(None, None)
            sim.force_step = sim.step
        if status == WRAPPED:
            be._checked = True  # the displacement was checked before the wrap
        if status in (REBUILD, WRAPPED):
            return done, True
        if status == NONFINITE:
            sim.step += 1
            sim.stats.force_evals += 1
            sim._check_finite(ForceResult(None, None, finite=False), sim.step)  # the per-step path's error
        return done, False
