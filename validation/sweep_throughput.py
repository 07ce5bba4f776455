"""Sweep throughput and Dask overhead (issue 18, acceptance 1 and 4).

    PYTHONPATH=. python -m validation.sweep_throughput [--steps 2000] [--out DIR]

An LJ isotherm, 7 densities x 3 seeds, 500 atoms, NVT at T = 1.5 (tests/inputs/in.isotherm with
cells 5), cpu backend, 1 numba thread per run:
  serial: the 21 runs one after another in this process (Simulation.from_lammps);
  local:  mdgpu.sweep on a LocalCluster of 2 worker processes (cluster start timed apart);
  tcp:    the same sweep against `dask scheduler` + 2 `dask worker` processes on localhost TCP;
          its per-run results must equal the local ones;
  overhead: round trip of an empty Dask task (submit -> result, one at a time), and per run
          of the sweep on 1 worker: (sweep wall - sum of the runs' own wall) / runs.
Prints one JSON object; writes the local sweep's results.csv/json and plot.png into --out.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import mdgpu

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
INPUT = os.path.join(ROOT, "tests", "inputs", "in.isotherm")
SAME = ["rho", "seed", "status", "n_rows"] + [c + e for c in ("Temp", "PotEng", "TotEng", "Press") for e in ("", "_err")]


def noop():
    return None


def main(argv=None):
    p = argparse.ArgumentParser()
    p.add_argument("--steps", default="2000")
    p.add_argument("--repeats", type=int, default=2)
    p.add_argument("--out", default=os.path.join(ROOT, "validation", "sweep_isotherm"))
    args = p.parse_args(argv)
    from distributed import Client, LocalCluster
    grid = {"rho": "0.6:0.9:7", "seed": "1,2,3", "cells": "5", "equil": "1000", "steps": args.steps}
    from mdgpu.sweep import combinations
    runs = combinations(grid)
    res = {"runs": len(runs), "atoms": 500, "steps": 1000 + int(args.steps), "load_before": os.getloadavg()[0]}

    warm = {"rho": "0.8", "cells": "5", "equil": "0", "steps": "10"}  # loads numba's cache (or compiles) first
    mdgpu.Simulation.from_lammps(INPUT, variables=warm, backend="cpu", threads=1).close()
    scratch = tempfile.mkdtemp(prefix="sweep-bench-")
    t = time.perf_counter()
    two = Client(LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=":0", worker_dashboard_address=":0"))
    res["local_cluster_start_s"] = time.perf_counter() - t
    one = Client(LocalCluster(n_workers=1, threads_per_worker=1, dashboard_address=":0", worker_dashboard_address=":0"))
    for k, c in enumerate((two, one)):
        mdgpu.sweep(INPUT, {**warm, "seed": "1,2"}, client=c, out=os.path.join(scratch, f"warm{k}"), backend="cpu",
                    echo=None)
    t = time.perf_counter()
    for _ in range(200):
        one.submit(noop, pure=False).result()
    res["empty_task_round_trip_s"] = (time.perf_counter() - t) / 200
    # Interleaved repeats: the VM is shared, its speed drifts between minutes.
    serial, local2, local1, overhead = [], [], [], []
    for rep in range(args.repeats):
        t = time.perf_counter()
        for v in runs:
            mdgpu.Simulation.from_lammps(INPUT, variables=v, backend="cpu", threads=1).close()
        serial.append(time.perf_counter() - t)
        t = time.perf_counter()
        local = mdgpu.sweep(INPUT, grid, client=two, out=args.out if rep == 0 else os.path.join(scratch, f"two{rep}"),
                            backend="cpu", echo=None, resume=False)
        local2.append(time.perf_counter() - t)
        t = time.perf_counter()
        rows = mdgpu.sweep(INPUT, grid, client=one, out=os.path.join(scratch, f"one{rep}"), backend="cpu",
                           echo=None, resume=False).to_dict("records")
        local1.append(time.perf_counter() - t)
        overhead.append((local1[-1] - sum(r["wall_s"] for r in rows)) / len(rows))
    res.update(serial_s=serial, sweep_2_workers_s=local2, sweep_1_worker_s=local1,
               ratio_serial_over_2_workers=[a / b for a, b in zip(serial, local2)],
               ratio_1_worker_over_2_workers=[a / b for a, b in zip(local1, local2)],
               per_run_overhead_s=overhead)
    for c in (two, one):
        c.cluster.close()
        c.close()

    # the same sweep on a TCP scheduler + 2 dask-worker processes
    env = {**os.environ, "PYTHONPATH": ROOT}
    sf = os.path.join(scratch, "scheduler.json")
    dask = [sys.executable, "-m", "dask"]
    procs = [subprocess.Popen(dask + ["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                                      "--scheduler-file", sf], env=env, stderr=subprocess.DEVNULL)]
    try:
        addr = None
        while addr is None:
            try:
                with open(sf) as fh:
                    addr = json.load(fh)["address"]
            except (OSError, ValueError, KeyError):
                time.sleep(0.1)
        procs += [subprocess.Popen(dask + ["worker", addr, "--nthreads", "1", "--no-dashboard"], env=env,
                                   stderr=subprocess.DEVNULL) for _ in range(2)]
        with Client(addr) as c:
            c.wait_for_workers(2)
            mdgpu.sweep(INPUT, {**warm, "seed": "1,2"}, client=c, out=os.path.join(scratch, "warm3"), backend="cpu",
                        echo=None)
            t = time.perf_counter()
            tcp = mdgpu.sweep(INPUT, grid, client=c, out=os.path.join(scratch, "tcp"), backend="cpu", echo=None)
            res["tcp_sweep_s"] = time.perf_counter() - t
    finally:
        for pr in procs:
            pr.terminate()
        for pr in procs:
            pr.wait()
    a, b = local.to_dict("records"), tcp.to_dict("records")
    res["tcp_equals_local"] = [{k: r[k] for k in SAME} for r in a] == [{k: r[k] for k in SAME} for r in b]
    res["load_after"] = os.getloadavg()[0]
    res["press_by_rho"] = {f"{r['rho']:g}/{r['seed']}": [round(r["Press"], 4), round(r["Press_err"], 4)] for r in a}
    print(json.dumps(res))


if __name__ == "__main__":
    main()
