"""The launch-path section of ``device_check`` (GPU only; not run in CI): numba dispatch,
prepared launches (prepared.py) and CUDA-graph segments (graphs.py) timed per launch and per
step, and the device fixes run through each path against the cpu backend.

Per launch: one kernel launched LAUNCHES times on a 1-block grid (``fill_int``, 5 arguments,
and ``final_integrate`` of a 4000-atom state, 9 arguments): host issue time and wall time
per launch; for the graph path a graph of LAUNCHES nodes launched once.
Per step: in.lj (fcc 0.8442, T 1.44, lj/cut 2.5, every 20 check no, fix nve, thermo 100)
at 4000 and 32000 atoms, Loop time per step of a 300-step run after a warm-up run; the
three paths' thermo rows must be identical (same launches, same bits).
Fixes: a 500-atom melt with each fix set below, 40 steps, thermo 10, every path against the
cpu backend (largest relative difference of the thermo columns; double precision).
"""
from __future__ import annotations

import contextlib
import faulthandler
import signal
import sys
import time

import numpy as np

LAUNCHES = 2000

INLJ = """units lj
atom_style atomic
lattice fcc 0.8442
region box block 0 {c} 0 {c} 0 {c}
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.44 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
neighbor 0.3 bin
neigh_modify delay 0 every {every} check {check}
{fixes}
thermo {thermo}
thermo_style custom step temp pe etotal press
"""
FIX_SETS = {
    "nve": "fix 1 all nve",
    "nvt": "fix 1 all nvt temp 1.44 1.2 0.5",
    "langevin": "fix 1 all nve\nfix 2 all langevin 1.44 1.44 0.5 48279",
    "force fixes": "region lo block INF INF INF INF INF 1.5\ngroup lo region lo\nfix 1 all nve\n"
                   "fix 2 lo setforce 0.0 NULL 0.0\nfix 3 all addforce 0.1 0.0 0.0\n"
                   "fix 4 lo aveforce NULL 0.0 NULL",
    "momentum": "fix 1 all nve\nfix 2 all momentum 5 linear 1 1 1 angular",
    "npt": "fix 1 all npt temp 1.44 1.44 0.5 iso 1.0 1.0 5.0",
}
PATHS = ("numba", "prepared", "graph")
FIX_CELLS = 5  # fcc cells per side of the fixes' melt (500 atoms)


@contextlib.contextmanager
def alarm(seconds, what):
    """Raise TimeoutError in the main thread after ``seconds``; a hang inside a driver call
    (where Python cannot interrupt) is ended 30 s later by faulthandler, tracebacks printed."""
    def ring(signum, frame):
        raise TimeoutError(f"{what} took more than {seconds} s")
    old = signal.signal(signal.SIGALRM, ring)
    signal.alarm(int(seconds))
    faulthandler.dump_traceback_later(int(seconds) + 30, exit=True, file=sys.stderr)
    try:
        yield
    finally:
        signal.alarm(0)
        faulthandler.cancel_dump_traceback_later()
        signal.signal(signal.SIGALRM, old)


def _sim(text, path, backend="cuda"):
    """A Simulation set up from ``text`` on ``path`` (numba | prepared | graph)."""
    import mdgpu
    from . import graphs
    sim = mdgpu.Simulation.from_string(text, backend=backend)
    if backend == "cuda":
        graphs.ENABLED = path == "graph"
        if path == "numba":
            sim.backend._prepared = None
            sim.backend.launch_path = "numba"
        elif sim.backend._prepared is None:
            raise RuntimeError(f"the {path} path needs prepared launches, which are off here "
                               f"({sim.backend.launch_fallback or 'no driver API'})")
    return sim


def per_launch(out, systems):
    """``systems``: device_check's (bench_pair, fcc_state), passed in (no import back)."""
    from numba import cuda
    from . import control as C
    from . import prepared
    from .backend import CUDABackend
    bench_pair, fcc_state = systems
    from .graphs import DriverGraph
    from .precision import BLOCK
    be = CUDABackend("double", launch="prepared")
    st = fcc_state(10)
    be.attach(st, bench_pair().tables(), 0.3)
    slot = be.ctl[C.NCTL - 1:C.NCTL]  # an unused control slot; count 0 writes nothing
    cases = {"fill_int (5 args)": (be.k.fill_int, (be.ctl, C.ALWAYS, slot, 0, 0)),
             "final_integrate (9 args)": (be.k.final_integrate, (be.ctl, be.v, be.f, be.types, be.mass, be.mask, 0,
                                                                 be.n, 0.0))}
    res = {}
    for name, (kern, args) in cases.items():
        pl = prepared.PreparedLaunch(kern, 1, args)
        row = {}
        for path in PATHS:
            if path == "graph":
                g = DriverGraph([pl] * LAUNCHES)
                g.launch()
                cuda.synchronize()
                t0 = time.perf_counter()
                g.launch()
                t1 = time.perf_counter()
            else:
                go = (lambda: kern[1, BLOCK](*args)) if path == "numba" else pl.launch
                for _ in range(20):
                    go()
                cuda.synchronize()
                t0 = time.perf_counter()
                for _ in range(LAUNCHES):
                    go()
                t1 = time.perf_counter()
            cuda.synchronize()
            t2 = time.perf_counter()
            row[path] = {"host_us": (t1 - t0) / LAUNCHES * 1e6, "wall_us": (t2 - t0) / LAUNCHES * 1e6}
            print(f"  per launch {name:26s} {path:8s} host {row[path]['host_us']:7.2f} us  wall "
                  f"{row[path]['wall_us']:7.2f} us", flush=True)
        res[name] = row
    out["per_launch"] = res


def per_step(out, quick):
    res, ok = {}, True
    for cells in ((10, 20) if not quick else (10,)):
        text = INLJ.format(c=cells, every=20, check="no", fixes="fix 1 all nve", thermo=100)
        rows = {}
        for path in PATHS:
            sim = _sim(text, path)
            sim.command("run 100")  # compile / load the kernels, prepare the launches
            nsteps = 300
            sim.command(f"run {nsteps}")
            be = sim.backend
            seg = be.last_segments
            ran = "graph" if seg is not None and seg.replays else be.launch_path
            rows[path] = {"us_per_step": sim.loop_time / nsteps * 1e6, "ran": ran,
                          "graph_failed": None if seg is None else seg.failed,
                          "captures": 0 if seg is None else seg.captures,
                          "replays": 0 if seg is None else seg.replays,
                          "thermo": {k: np.asarray(v).tolist() for k, v in sim.thermo.items()}}
            sim.close()
            natoms = 4 * cells ** 3
            r = rows[path]
            print(f"  per step {natoms:6d} atoms {path:8s} {r['us_per_step']:8.1f} us/step "
                  f"({1e6 / r['us_per_step']:.0f} steps/s), ran {r['ran']}"
                  f"{', graph failed: ' + r['graph_failed'] if r['graph_failed'] else ''}", flush=True)
            if r["ran"] != path:
                ok = False
                print(f"  FAIL: the {path} path ran as {r['ran']}", flush=True)
        base = rows["numba"]["thermo"]
        for path in PATHS[1:]:
            same = all(rows[path]["thermo"][k] == base[k] for k in base)
            rows[path]["thermo_identical_to_numba"] = same
            ok &= same
            print(f"  per step {path:8s} thermo identical to numba: {same}", flush=True)
        res[str(4 * cells ** 3)] = rows
    out["per_step"] = res
    return ok


def fixes_against_cpu(out):
    res, ok = {}, True
    for name, fixes in FIX_SETS.items():
        text = INLJ.format(c=FIX_CELLS, every=1, check="yes", fixes=fixes, thermo=10) + "run 40\n"
        ref = _sim(text, None, backend="cpu")
        want = ref.thermo
        ref.close()
        for path in PATHS:
            sim = _sim(text, path)
            got = sim.thermo
            sim.close()
            err = max(float(np.max(np.abs(np.asarray(got[k]) - np.asarray(want[k])) /
                                   np.maximum(np.abs(np.asarray(want[k])), 1e-300)))
                      for k in want if k != "Step")
            good = err <= 1e-8
            ok &= good
            res[f"{name}/{path}"] = {"max_rel_diff": err, "ok": good}
            print(f"  fixes {name:12s} {path:8s} max rel diff vs cpu {err:.2e} {'ok' if good else 'FAIL'}",
                  flush=True)
    out["fixes"] = res
    return ok


def check_paths(results, quick, systems):
    import os
    os.environ["MDGPU_CUDA_LAUNCH"] = "auto"  # backends made from here on: prepared where possible
    out = results["paths"] = {}
    print("launch paths", flush=True)
    per_launch(out, systems)
    ok = per_step(out, quick)
    ok &= fixes_against_cpu(out)
    out["ok"] = bool(ok)
    if not ok:
        raise RuntimeError("a launch path failed its check (see above)")
