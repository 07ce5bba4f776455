"""CUDA graphs of run segments: the K steps between two steps where Python must act (output,
a callback, an end_of_step, a dump or a demand) are recorded once per configuration as a
list of prepared launches, made into one CUDA graph, and replayed with one driver call.

Which steps: those of a run whose per-step fixes all describe their step by ``segment_ops``
(the engine's compiled-step contract, fix/nve.py: hook, primitive, group bit, args; the
primitives here are nve_initial, nve_final, set_f), on a periodic box with a fixed shape. A
step in a graph is the per-step path's launches with the rebuild decision on the device
(``backend.gated``: ``decide`` + gated rebuild launches, results identical to the host
schedule, cuda_sim_launches.py), so nothing is read back inside a segment.

Configuration key: (K, the steps that may rebuild (check no), every/delay/check, dt, the op table, the
list stride and array identities through the prepared launches' keys). A new key records
and instantiates a new graph (a few kept); a capture that fails (no driver graph API, an
instantiate error) falls back to prepared launches for the rest of the run, and the run's
log says which path ran and why.
"""
from __future__ import annotations

import os

from ..base import ForceResult
from .precision import BLOCK

#: MDGPU_CUDA_GRAPHS=0 turns graph segments off for a process
ENABLED = os.environ.get("MDGPU_CUDA_GRAPHS", "1") != "0"
#: graphs need the driver path (prepared launches); the simulator tests clear this and put a
#: replay of the recorded numba launches in ``build_graph``'s place
REQUIRE_DRIVER = True
STEP_HOOKS = ("initial_integrate", "post_integrate", "post_force", "final_integrate")
HOOK_ORDER = {"initial_integrate": 0, "post_force": 1, "final_integrate": 2}
PRIMITIVES = ("nve_initial", "nve_final", "set_f")
PATCHABLE = ("initial_integrate", "final_integrate", "compute_forces", "neighbor_step", "group_set", "_launch")
MIN_STEPS = 2  # a segment shorter than this runs per step
KEEP = 8  # graphs kept per run (keys differ by the rebuild phase at a segment's start)


def step_ops(sim):
    """((hook, primitive, bit, dim, value), ...) of the run's fixes in LAMMPS's hook order, or
    None when some fix has a per-step hook that its ops do not describe."""
    rows = []
    for fix in sim.fixes:
        offer = getattr(fix, "segment_ops", None)
        ops = offer(sim) if offer is not None else None
        if ops is None:
            if any(hasattr(fix, h) for h in STEP_HOOKS):
                return None
            continue
        hooks = {h for h, *_ in ops}
        if any(hasattr(fix, h) and h not in hooks for h in STEP_HOOKS):
            return None
        for hook, prim, bit, args in ops:
            if hook not in HOOK_ORDER or prim not in PRIMITIVES:
                return None
            dim, val = (tuple(args) + (0, 0.0))[:2]
            rows.append((hook, prim, int(bit), int(dim), float(val)))
    return tuple(sorted(rows, key=lambda r: HOOK_ORDER[r[0]]))  # stable: fix order within a hook


class DriverGraph:
    """A chain of kernel nodes from prepared launches, instantiated once (cuda.bindings)."""

    def __init__(self, launches):
        from cuda.bindings import driver as cu
        self.launches = launches  # the argument buffers stay alive with the graph
        err, self.graph = cu.cuGraphCreate(0)
        _check(err, "cuGraphCreate")
        prev = []
        for pl in launches:
            p = cu.CUDA_KERNEL_NODE_PARAMS()
            p.func = pl.handle
            p.gridDimX, p.gridDimY, p.gridDimZ = pl.nblocks, 1, 1
            p.blockDimX, p.blockDimY, p.blockDimZ = BLOCK, 1, 1
            p.sharedMemBytes = 0
            p.kernelParams = pl.buf.address
            err, node = cu.cuGraphAddKernelNode(self.graph, prev, len(prev), p)
            _check(err, f"cuGraphAddKernelNode({pl.name})")
            prev = [node]
        err, self.exec = cu.cuGraphInstantiate(self.graph, 0)
        _check(err, "cuGraphInstantiate")

    def launch(self):
        from cuda.bindings import driver as cu
        err, = cu.cuGraphLaunch(self.exec, 0)
        _check(err, "cuGraphLaunch")


def _check(err, what):
    from cuda.bindings import driver as cu
    if err != cu.CUresult.CUDA_SUCCESS:
        raise RuntimeError(f"{what} failed: {err}")


def build_graph(records):
    """The replayable object for recorded launches ([PreparedLaunch])."""
    return DriverGraph(records)


class GraphSegments:
    """Plans the run's segments and replays one graph per configuration (made by
    CUDABackend.segment_runner)."""

    def __init__(self, sim, last_step, every, callback, ops):
        self.sim, self.last_step, self.ops = sim, last_step, ops
        self.cb_every = every if callback is not None else 0
        self.thermo_every = sim.thermo_settings.every
        self.eos = [f.nevery for f in sim.fixes if hasattr(f, "end_of_step")]
        self.dumps = list(sim.dumps)
        self.demanders = list(sim._demanders)
        self.graphs = {}
        self.captures = self.replays = 0
        self.failed = None
        sim.output.print("cuda launches: graph segments (prepared launches outside them)")

    @classmethod
    def for_run(cls, sim, last_step, every, callback, require_driver=True):
        be, st = sim.backend, sim.state
        if not ENABLED or st.natoms == 0 or (require_driver and be._prepared is None):
            return None
        if be.box_change or be.handles_domain or be.triclinic or not be.decides_rebuild_on_device:
            return None
        if getattr(st.box, "changing", False) or any(name in vars(be) for name in PATCHABLE):
            return None
        ops = step_ops(sim)
        if ops is None:
            return None
        return cls(sim, last_step, every, callback, ops)

    def warm_up(self):
        """Nothing to compile ahead: a segment's graph is recorded at its first use (the
        kernels are those of the per-step path, compiled by the run's set-up)."""

    def plan(self, limit):
        """Steps among the next ``limit`` that need no Python (as the cpu segments plan them)."""
        sim = self.sim
        s0 = sim.step + 1
        end = min(s0 + limit, self.last_step)
        for e in (self.thermo_every, self.cb_every, *self.eos):
            if e > 0:
                end = min(end, (s0 + e - 1) // e * e)
        if self.dumps or self.demanders:
            for s in range(s0, end):
                if any(d.due(s) for d in self.dumps) or any(c.demand_at(sim, s) for c in self.demanders):
                    return s - s0
        return max(0, end - s0)

    def _enqueue_steps(self, m):
        """The launches of m steps, the per-step loop's order, the decision on the device."""
        sim, be, st = self.sim, self.sim.backend, self.sim.state
        nb = sim.neighbor
        dtf = 0.5 * sim.dt * sim.units.ftm2v
        be.gated = True
        try:
            for _ in range(m):
                for hook, prim, bit, dim, val in self.ops:
                    if prim == "nve_initial":
                        be.initial_integrate(st, sim.dt, dtf, bit)
                be.neighbor_step(st, nb.every, nb.delay, nb.check, 0.5 * nb.skin)
                be.compute_forces(st, False, False)
                for hook, prim, bit, dim, val in self.ops:
                    if prim == "set_f":
                        be.group_set(st, bit, "f", dim, val)
                for hook, prim, bit, dim, val in self.ops:
                    if prim == "nve_final":
                        be.final_integrate(st, dtf, bit)
        finally:
            be.gated = False

    def advance(self, limit):
        """Run up to ``limit`` steps as one graph; returns (steps done, False)."""
        if self.failed is not None:
            return 0, False
        m = self.plan(limit)
        if m < MIN_STEPS:
            return 0, False
        sim, be = self.sim, self.sim.backend
        nb = sim.neighbor
        # check yes: every step's launches are the same (the device decides); check no: the
        # steps whose gated build is enqueued follow from ago at the start
        phase = None if nb.check else tuple(a >= nb.delay and a % nb.every == 0
                                            for a in range(be._ago + 1, be._ago + m + 1))
        key = (m, phase, nb.every, nb.delay, bool(nb.check), sim.dt, self.ops, be.stride, id(be.nbr))
        graph = self.graphs.get(key)
        be._set_schedule("device")  # outside the recording: ctl[AGO] from the host
        if graph is None:
            ago0 = be._ago
            try:
                records = be.record_launches(lambda: self._enqueue_steps(m))
                graph = build_graph(records)
            except Exception as e:  # fall back: the loop runs these steps itself
                be._gated_ago = be._ago = ago0
                self.failed = f"{type(e).__name__}: {e}"
                sim.output.print(f"cuda launches: graph capture failed ({self.failed}); "
                                 f"{be.launch_path} launches for the rest of the run")
                return 0, False
            if len(self.graphs) >= KEEP:
                self.graphs.pop(next(iter(self.graphs)))
            self.graphs[key] = graph
            self.captures += 1
        graph.launch()
        self.replays += 1
        be.launches += 1
        be._set_schedule("host")  # ago and builds back from the device-decided steps
        sim.step += m
        sim.stats.force_evals += m
        be.graph_steps = getattr(be, "graph_steps", 0) + m
        sim._last_result = sim.force_result = ForceResult(None, None)
        sim.force_step = sim.step
        return m, False
