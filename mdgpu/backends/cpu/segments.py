"""Compiled run segments of the cpu backend: the steps between two steps where Python must act
run inside ONE compiled call, so the run loop is entered once per segment, not once per step.

A segment step is LAMMPS's Verlet step with no output: the fixes' initial-integrate ops, the
neighbour decision (every/delay/check with the displacement test), the ghost update, the
force-only pair driver, the buffer reduction, the finiteness probe, the post-force and
final-integrate ops. It is the per-step path's arithmetic in the same order, run by copies of
the same kernels, so its results are the same bits.

Where Python must act the segment ends BEFORE that step (planned in :meth:`Segments.plan`): a
thermo step, the run's last step, a callback step, a fix's end_of_step step, a step a dump is
due or a fix/dump demands energy, virial or per-atom tallies. Data-dependent exits happen
inside a step: a rebuild decided (the step's initial integrate and decision are done; the run
loop resumes that step at the build) and a non-finite force (the per-step path's error).

Fix plug-in: a fix offers ``segment_ops(sim)`` -> a list of ``(hook, primitive, bit, args)``
(hook: initial_integrate | post_force | final_integrate; primitive: one of PRIMITIVES), or None
when it has no compiled path in its current configuration. A fix with a per-step hook and no
ops makes the run take the per-step path throughout; end_of_step only ends segments.

Layout: x, v, f (n, 3) float64 C order, types/mask int32, mass (ntypes + 1) float64; the op
table is int64 (op, bit, dim) rows plus a float64 value per op. Precision: double and mixed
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
from . import ghosts, integrate, pair_kernels

#: module switch: False runs every step through the Python loop (benchmarks, tests);
#: MDGPU_SEGMENTS=0 in the environment sets it for a whole process (A/B child processes)
ENABLED = os.environ.get("MDGPU_SEGMENTS", "1") != "0"

HOOKS = {"initial_integrate": 0, "post_force": 1, "final_integrate": 2}
# Primitives a fix's ops may name (the backend's group primitives, not fix names).
NVE_INITIAL, NVE_FINAL, SET_F = 1, 2, 3
PRIMITIVES = {"nve_initial": NVE_INITIAL, "nve_final": NVE_FINAL, "set_f": SET_F}
# Per-step fix hooks a segment must reproduce (end_of_step and setup are not per step).
STEP_HOOKS = ("initial_integrate", "post_integrate", "post_force", "final_integrate")

DONE, REBUILD, NONFINITE = 0, 1, 2
# The backend methods a segment step stands in for.
PATCHABLE = ("initial_integrate", "final_integrate", "compute_forces", "moved_too_far", "group_set",
             "build_neighbors")


def _copy(dispatcher, **opts):
    """A jit-callable copy of a kernel's Python function compiled with ``opts`` (its own
    options, ``parallel`` set by the caller): a distinct function object per variant."""
    f = dispatcher.py_func
    g = pytypes.FunctionType(f.__code__, f.__globals__, f.__name__, f.__defaults__, f.__closure__)
    g.__qualname__ = f.__qualname__
    base = {k: v for k, v in dispatcher.targetoptions.items() if k in ("fastmath", "error_model")}
    base.update(opts)
    register_jitable(**base)(g)
    return g


@functools.lru_cache(None)
def make_segment(one_type, multi_type, parallel):
    """The segment driver for one pair style's force-only drivers (pair_kernels.kernels(...,
    False)); ``parallel``: the kernels' prange loops run on threads (False: one thread, no
    parfor launch per loop).

    seg(nsteps, x, v, f, types, mass, mask, ops, vals, dtf, dtv, ago, every, delay, check,
        xhold, trigger, xall, src, img, L, one, nbro, nbr, count, stride, bounds, p11, cutsq11,
        types_all, coeff, cutsq, fbuf, tmp, acc) -> (steps done, status, ago, dangerous)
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

    @register_jitable
    def apply(hook, ops, vals, x, v, f, types, mass, mask, dtf, dtv):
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
                val = vals[r]
                for i in range(x.shape[0]):
                    if mask[i] & bit:
                        f[i, d] = val

    @njit(cache=True)
    def seg(nsteps, x, v, f, types, mass, mask, ops, vals, dtf, dtv, ago, every, delay, check,
            xhold, trigger, xall, src, img, L, onetype, nbro, nbr, count, stride, bounds, p11, cutsq11,
            types_all, coeff, cutsq, fbuf, tmp, acc):
        # jit options are not in the cache key (the closure's cells are): P tells the
        # threaded and the serial variant apart there
        par = P  # noqa: F841
        n = x.shape[0]
        for k in range(nsteps):
            apply(0, ops, vals, x, v, f, types, mass, mask, dtf, dtv)
            # the run loop's _decide_rebuild
            ago += 1
            if ago >= delay and ago % every == 0:
                if not check:
                    return k, REBUILD, ago, False
                if moved(x, xhold, trigger) > 0:
                    return k, REBUILD, ago, ago == max(every, delay)
            upd(x, xall, src, img, L)
            if onetype:
                one(xall, nbro, n, nbr, count, stride, bounds, p11, cutsq11, fbuf, tmp, acc)
            else:
                multi(xall, types_all, nbro, n, nbr, count, stride, bounds, coeff, cutsq, fbuf, acc)
            red(fbuf, f)
            for c in range(acc.shape[0]):
                if not np.isfinite(acc[c, 7]):
                    return k, NONFINITE, ago, False
            apply(1, ops, vals, x, v, f, types, mass, mask, dtf, dtv)
            apply(2, ops, vals, x, v, f, types, mass, mask, dtf, dtv)
        return nsteps, DONE, ago, False

    return seg


def fix_ops(sim):
    """The op table of the run's fixes, in LAMMPS's hook order, or None when some fix has a
    per-step hook without a compiled path."""
    rows, vals = [], []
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
            dim, val = (args + (0, 0.0))[:2] if args else (0, 0.0)
            rows.append((HOOKS[hook], PRIMITIVES[prim], int(bit), int(dim)))
            vals.append(float(val))
    # stable sort by hook keeps the fixes' order within each hook (the per-step loop's order)
    order = sorted(range(len(rows)), key=lambda r: rows[r][0])
    ops = np.array([rows[r] for r in order], dtype=np.int64).reshape(-1, 4)
    return ops, np.array([vals[r] for r in order], dtype=np.float64)


class Segments:
    """Plans and runs the compiled segments of one run (made by CPUBackend.segment_runner)."""

    def __init__(self, sim, last_step, every, callback, ops, vals):
        self.sim, self.last_step = sim, last_step
        self.cb_every = every if callback is not None else 0
        self.ops, self.vals = ops, vals
        self.thermo_every = sim.thermo_settings.every
        self.eos = [f.nevery for f in sim.fixes if hasattr(f, "end_of_step")]
        self.dumps = list(sim.dumps)
        self.demanders = list(sim._demanders)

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
        table = fix_ops(sim)
        if table is None:
            return None
        return cls(sim, last_step, every, callback, *table)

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

    def _call(self, m):
        """(segment driver, its arguments) for ``m`` steps from the current state."""
        sim, be, st = self.sim, self.sim.backend, self.sim.state
        nb = sim.neighbor
        dtf = 0.5 * sim.dt * sim.units.ftm2v
        one_type, multi_type = be.drivers[False]
        seg = make_segment(one_type, multi_type, be.nthreads > 1)
        half = 0.5 * nb.skin
        return seg, (
            m, st.x, st.v, st.f, st.types, st.mass, st.mask, self.ops, self.vals, dtf, float(sim.dt),
            sim._ago, nb.every, nb.delay, bool(nb.check), be.xhold, half * half, be.xall, be.src, be.img,
            np.ascontiguousarray(st.box.lengths, dtype=np.float64), st.ntypes == 1, be._nbro, be._nbr,
            be._count, be.stride, be.bounds, be.p11, be.cutsq[1, 1], be.types_all, be.coeff, be.cutsq,
            be.fbuf, be.tmp, be.acc)

    def warm_up(self):
        """Compile (or load from numba's cache) this run's segment driver before the Loop time."""
        seg, args = self._call(1)
        seg.compile(tuple(numba.typeof(a) for a in args))

    def advance(self, limit):
        """Run up to ``limit`` steps compiled; returns (steps completed, resumed): resumed
        means the next step's initial integrate and rebuild decision are done (rebuild due),
        so the run loop takes that step from the build on."""
        m = self.plan(limit)
        if m <= 0:
            return 0, False
        sim, be = self.sim, self.sim.backend
        seg, args = self._call(m)
        done, status, ago, dangerous = seg(*args)
        sim._ago = ago
        sim.step += done
        be.segment_steps = getattr(be, "segment_steps", 0) + done
        sim.stats.force_evals += done
        if done:
            sim._last_result = sim.force_result = ForceResult(None, None)
            sim.force_step = sim.step
        if status == REBUILD:
            sim.stats.dangerous += bool(dangerous)
            return done, True
        if status == NONFINITE:
            sim.step += 1
            sim.stats.force_evals += 1
            sim._check_finite(ForceResult(None, None, finite=False), sim.step)  # the per-step path's error
        return done, False
