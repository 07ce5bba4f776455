"""One-shot check of the cuda backend on a GPU machine (not run in CI; needs no LAMMPS).

    python -m mdgpu.backends.cuda.device_check --out DIR [--sizes 32000,256000] [--quick] [--budget 290]

Prints and writes DIR/device_check.json:
  versions     python, numpy, numba, numba-cuda, GPU name, compute capability, memory
  correctness  4000-atom in.lj state: every precision x force path x sort variant against
               the cpu backend (max force error / max |f|, energy and virial relative errors)
  per size (in.lj fcc 0.8442, T 1.44, rc 2.5, skin 0.3; default 32k, 256k, 1M atoms):
    cell build  wrap + cell index + sort, per sort variant (median of repeats, us)
    list build  full neighbour list after the cells (us), and the stride reached
    forces      list vs cell-direct, each precision (us per evaluation)
    steps       timesteps/s and atom-steps/s of the device-decided loop (every 20 check no,
                as in.lj; and every 1 check yes) per precision; launches per step; host
                enqueue time per step (time to issue a step without waiting) vs wall time
    memory      device bytes per atom after attach
  launch paths (paths.py): numba dispatch, prepared launches and CUDA-graph segments, each
               timed per launch (a 1-block kernel, host issue and wall) and per step (in.lj
               NVE at 4000 and 32000 atoms, thermo 100: graph segments of 99 steps), and the
               device fixes (nve, nvt, langevin, setforce/addforce/aveforce, momentum, npt)
               run through each path against the cpu backend (thermo rows)
A table is printed last. Budget: --budget (290 s) for the whole script, --section-timeout
(150 s) per section, each enforced by an alarm: a path that fails or hangs
stops the script with an error and a non-zero exit, never a silent hang; the JSON written
so far stays.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time

import numpy as np

DT = 0.005
# in.lj's pair_style and pair_coeff lines
BENCH_PAIR = ("lj/cut", ["2.5"], ["1", "1", "1.0", "1.0", "2.5"])


def fcc_state(ncell, seed=87287):
    from ...state import Box, State
    a = (4.0 / 0.8442) ** (1.0 / 3.0)
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    g = np.stack(np.meshgrid(*[np.arange(ncell)] * 3, indexing="ij"), -1).reshape(-1, 3)
    x = ((g[:, None, :] + basis[None]) * a).reshape(-1, 3)
    L = ncell * a
    st = State(box=Box(np.zeros(3), np.full(3, L)), ntypes=1)
    st.add_atoms(x, 1)
    st.mass[1] = 1.0
    st.mass_set[1] = True
    rng = np.random.default_rng(seed)
    v = rng.normal(0, np.sqrt(1.44), x.shape)
    st.v = v - v.mean(axis=0)
    return st


def bench_pair():
    """in.lj's pair style, from the style registry (this benchmark script states in.lj's input;
    the backend's kernels themselves name no style)."""
    from ... import styles
    name, args, coeff = BENCH_PAIR
    p = styles.lookup("pair", name)(1)
    p.settings(args)
    p.coeff(coeff)
    return p


def copy_state(st):
    from ...state import State
    new = State(box=st.box, ntypes=st.ntypes)
    for k in ("x", "v", "f", "types", "ids", "image", "mask"):
        if hasattr(st, k):
            setattr(new, k, getattr(st, k).copy())
    new.mass, new.mass_set = st.mass.copy(), st.mass_set.copy()
    return new


def sync():
    from numba import cuda
    cuda.synchronize()


def timed(fn, repeat=5):
    fn()
    sync()
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        sync()
        ts.append(time.perf_counter() - t)
    return float(np.median(ts))


def versions():
    import numba
    from numba import cuda
    out = {"python": platform.python_version(), "numpy": np.__version__, "numba": numba.__version__}
    try:
        import numba_cuda
        out["numba_cuda"] = numba_cuda.__version__
    except Exception as e:  # pragma: no cover
        out["numba_cuda"] = repr(e)
    dev = cuda.get_current_device()
    out["gpu"] = dev.name.decode() if isinstance(dev.name, bytes) else str(dev.name)
    out["cc"] = list(dev.compute_capability)
    free, total = cuda.current_context().get_memory_info()
    out["gpu_memory_total_gb"] = total / 2**30
    return out


def correctness(results):
    from .. import make_backend
    from .backend import CUDABackend
    from .cell_list import VARIANTS
    st = fcc_state(10)  # 4000 atoms
    params = bench_pair()

    def evaluate(be):
        s = copy_state(st)
        be.attach(s, params.tables(), 0.3)
        be.build_neighbors(s)
        r = be.compute_forces(s, True, True)
        be.sync_to_host(s)
        return s.f[np.argsort(s.ids)], r.energy, r.virial

    f0, e0, w0 = evaluate(make_backend("cpu"))
    rows = []
    for prec in ("double", "mixed", "single"):
        for path in ("list", "cells"):
            for sort in VARIANTS:
                f, e, w = evaluate(CUDABackend(prec, sort=sort, force_path=path))
                rows.append({"precision": prec, "path": path, "sort": sort,
                             "force_err": float(np.abs(f - f0).max() / np.abs(f0).max()),
                             "energy_rel_err": float(abs(e - e0) / abs(e0)),
                             "virial_rel_err": float(np.abs(w - w0).max() / np.abs(w0).max())})
                r = rows[-1]
                ok = r["force_err"] <= (1e-12 if prec == "double" else 1e-4)
                print(f"  correctness {prec:6s} {path:5s} {sort:13s} force {r['force_err']:.2e} "
                      f"energy {r['energy_rel_err']:.2e} virial {r['virial_rel_err']:.2e} {'ok' if ok else 'FAIL'}",
                      flush=True)
                r["ok"] = bool(ok)
    results["correctness"] = rows


def bench_size(natoms_target, results, quick):
    from numba import cuda
    from . import control as C
    from .backend import CUDABackend
    from .cell_list import VARIANTS
    ncell = int(round((natoms_target / 4) ** (1 / 3)))
    st = fcc_state(ncell)
    n = st.natoms
    params = bench_pair()
    out = {"natoms": n}
    print(f"size {n} atoms", flush=True)
    # Cell build per sort variant (double storage; the sort is dtype-free).
    cb = {}
    for sort in VARIANTS:
        be = CUDABackend("double", sort=sort, reorder_every=0)
        be.attach(copy_state(st), params.tables(), 0.3)
        be.build_neighbors(st)
        geom = be._geom_record()

        def cells():
            be._launch(be.k.wrap_and_index, (n + 127) // 128, be.ctl, C.ALWAYS, be.x, be.image, n, be.lo, be.hi,
                       be.L, be.size, geom, be.cell_of, *be._vremap_args())
            be.cells.run(be.ctl, C.ALWAYS, be.cell_of)
        cb[sort] = timed(cells, 5 if quick else 10) * 1e6
        print(f"  cell build {sort:13s} {cb[sort]:9.1f} us", flush=True)
        if sort == VARIANTS[1]:
            out["list_build_us"] = timed(lambda: be._enqueue_list(C.ALWAYS), 5) * 1e6
            out["stride"] = be.stride
            print(f"  list build {out['list_build_us']:9.1f} us (stride {be.stride})", flush=True)
        del be
    out["cell_build_us"] = cb
    # Forces and steps per precision.
    out["forces_us"] = {}
    out["steps"] = {}
    for prec in ("double", "mixed", "single"):
        for path in ("list", "cells"):
            free0 = cuda.current_context().get_memory_info()[0]
            be = CUDABackend(prec, force_path=path)
            s = copy_state(st)
            be.attach(s, params.tables(), 0.3)
            be.build_neighbors(s)
            free1 = cuda.current_context().get_memory_info()[0]
            tf = timed(lambda: be.compute_forces(s, False, False), 5 if quick else 20) * 1e6
            out["forces_us"][f"{prec}/{path}"] = tf
            print(f"  forces {prec:6s} {path:5s} {tf:9.1f} us  ({(free0 - free1) / n:.0f} bytes/atom)", flush=True)
            if path == "list":
                out.setdefault("bytes_per_atom", {})[prec] = (free0 - free1) / n
                for every, check in ((20, False), (1, True)):
                    nsteps = max(20, min(400, int(4e7 / n))) if not quick else 20
                    be.compute_forces(s, False, False)
                    sync()
                    l0 = be.launches
                    t0 = time.perf_counter()
                    for step in range(1, nsteps + 1):
                        be.initial_integrate(s, DT, 0.5 * DT)
                        be.neighbor_step(s, every, 0, check, 0.15)
                        be.compute_forces(s, False, False)
                        be.final_integrate(s, 0.5 * DT)
                    t_issue = time.perf_counter() - t0
                    sync()
                    wall = time.perf_counter() - t0
                    builds, dangerous = be.neighbor_stats()
                    key = f"{prec}/every{every}{'check' if check else ''}"
                    out["steps"][key] = {
                        "steps": nsteps, "timesteps_per_s": nsteps / wall, "atom_steps_per_s": n * nsteps / wall,
                        "launches_per_step": (be.launches - l0) / nsteps, "host_issue_us_per_step": t_issue / nsteps * 1e6,
                        "wall_us_per_step": wall / nsteps * 1e6, "builds": builds, "dangerous": dangerous}
                    r = out["steps"][key]
                    print(f"  steps {key:22s} {r['timesteps_per_s']:9.1f} steps/s {r['atom_steps_per_s']:.3e} "
                          f"atom-steps/s, {r['launches_per_step']:.1f} launches/step, host "
                          f"{r['host_issue_us_per_step']:.0f} of {r['wall_us_per_step']:.0f} us/step", flush=True)
            del be, s
    results["sizes"].append(out)


def table(results):
    lines = ["", "natoms   | cell build us (" + ", ".join(results["sizes"][0]["cell_build_us"]) + ") | "
             "forces us list/cells (double, mixed, single) | steps/s every20 (double, mixed, single) | atom-steps/s mixed"]
    for s in results["sizes"]:
        cb = " ".join(f"{v:.0f}" for v in s["cell_build_us"].values())
        fo = " ".join(f"{s['forces_us'][f'{p}/list']:.0f}/{s['forces_us'][f'{p}/cells']:.0f}"
                      for p in ("double", "mixed", "single"))
        st = " ".join(f"{s['steps'][f'{p}/every20']['timesteps_per_s']:.0f}" for p in ("double", "mixed", "single"))
        lines.append(f"{s['natoms']:8d} | {cb} | {fo} | {st} | {s['steps']['mixed/every20']['atom_steps_per_s']:.2e}")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--sizes", default="32000")
    ap.add_argument("--quick", action="store_true", help="fewer repeats (a smoke run)")
    ap.add_argument("--section-timeout", type=int, default=150)
    ap.add_argument("--budget", type=int, default=290, help="seconds for the whole script (alarms included)")
    ap.add_argument("--skip", default="", help="comma list of sections to skip: correctness,paths,sizes")
    a = ap.parse_args(argv)
    from . import paths
    skip = set(a.skip.split(","))
    os.makedirs(a.out, exist_ok=True)
    t0 = time.perf_counter()
    results = {"versions": versions(), "sizes": []}
    print(json.dumps(results["versions"]), flush=True)
    path = os.path.join(a.out, "device_check.json")

    def save():
        results["elapsed_s"] = time.perf_counter() - t0
        with open(path, "w") as fh:
            json.dump(results, fh, indent=1)

    def section(name, fn, *args):
        if name in skip or (name.startswith("size ") and "sizes" in skip):
            return
        left = a.budget - (time.perf_counter() - t0)
        if left < 10:
            raise TimeoutError(f"no time left for section {name} within the {a.budget} s budget")
        try:
            with paths.alarm(min(a.section_timeout, left), name):
                fn(*args)
        except BaseException as e:
            results.setdefault("failed", []).append(f"{name}: {type(e).__name__}: {e}")
            save()
            print(f"FAILED section {name}: {type(e).__name__}: {e}", flush=True)
            raise
        save()  # partial results survive a later failure

    section("correctness", correctness, results)
    section("paths", paths.check_paths, results, a.quick, (bench_pair, fcc_state))
    for size in (int(s) for s in a.sizes.split(",") if s):
        section(f"size {size}", bench_size, size, results, a.quick)
    if results["sizes"]:
        print(table(results))
    save()
    ok = all(r["ok"] for r in results.get("correctness", [])) and results.get("paths", {}).get("ok", True)
    print(f"done in {time.perf_counter() - t0:.0f} s; correctness {'ok' if ok else 'FAILED'}; {path}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
