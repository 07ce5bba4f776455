"""mdgpu cpu backend against LAMMPS on small and dilute systems (issue 17, acceptance 1), side by
side: mdgpu 1 thread vs LAMMPS serial and mdgpu 2 threads vs LAMMPS ``-sf omp -pk omp 2``, each
pair alternated in fresh child processes (warm numba cache), median of ``--pairs`` pairs.

    python -m validation.bench_segments [--pairs 3] [--cases melt500,melt4000,melt32000,gas4096]
        [--compete] [--segments both|on|off] [--baseline TREE] [--json FILE]

``--compete`` runs a busy-loop process for the whole benchmark (the "other core is taken"
condition); ``--segments both`` also times mdgpu with MDGPU_SEGMENTS=0 (the per-step path);
``--baseline TREE`` also times the mdgpu of another source tree (PYTHONPATH=TREE: the code
before a change) in the same alternation.
Figure of merit: each engine's own "Loop time" (set-up excluded in both). Ratio = LAMMPS loop
time / mdgpu loop time (> 1: mdgpu faster). Prints the machine, date and load average.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time

from .bench_in_lj import LAMMPS_CHILD, loop_time

MELT = """units lj
atom_style atomic
lattice fcc 0.8442
region box block 0 {n} 0 {n} 0 {n}
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 3.0 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
neighbor 0.3 bin
neigh_modify every 20 delay 0 check no
fix 1 all nve
thermo {thermo}
run {steps}
"""

# The dilute gas of inputs/in.gas (rho 0.003, T 0.88, rc 3 with tail, check yes every step)
# on a simple cubic lattice of 16^3 = 4096 atoms.
GAS = """units lj
atom_style atomic
lattice sc 0.003
region box block 0 16 0 16 0 16
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 0.88 20240611 dist gaussian loop geom
pair_style lj/cut 3.0
pair_coeff 1 1 1.0 1.0
pair_modify tail yes
neighbor 0.5 bin
neigh_modify every 1 delay 0 check yes
fix 1 all nve
thermo {thermo}
run {steps}
"""

CASES = {
    "melt500": (MELT, dict(n=5, steps=4000, thermo=1000), 500),
    "melt4000": (MELT, dict(n=10, steps=500, thermo=100), 4000),
    "melt32000": (MELT, dict(n=20, steps=100, thermo=100), 32000),
    "gas4096": (GAS, dict(steps=1000, thermo=1000), 4096),
}

BUSY = "while True:\n    pass\n"


def lammps(path, threads, work):
    log = os.path.join(work, "log.lammps")
    extra = ["-sf", "omp", "-pk", "omp", str(threads)] if threads > 1 else []
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    subprocess.run([sys.executable, "-c", LAMMPS_CHILD, log, path, *extra], check=True, env=env, cwd=work,
                   stdout=subprocess.DEVNULL)
    return loop_time(log)


def mdgpu(path, threads, work, segments=True, tree=None):
    log = os.path.join(work, "log.mdgpu")
    env = dict(os.environ, MDGPU_SEGMENTS="1" if segments else "0")
    if tree is not None:
        env["PYTHONPATH"] = tree
    subprocess.run([sys.executable, "-m", "mdgpu", "run", path, "--backend", "cpu", "--threads", str(threads),
                    "--log", log, "--screen", "none"], check=True, env=env, cwd=work)
    return loop_time(log)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", type=int, default=3)
    ap.add_argument("--cases", default=",".join(CASES))
    ap.add_argument("--threads", default="1,2", help="thread counts (1: vs LAMMPS serial; >1: vs omp)")
    ap.add_argument("--compete", action="store_true")
    ap.add_argument("--segments", choices=("both", "on", "off"), default="on")
    ap.add_argument("--baseline", default=None, help="another source tree, timed as 'mdgpu baseline'")
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    busy = subprocess.Popen([sys.executable, "-c", BUSY]) if a.compete else None
    figures = {}
    load0 = os.getloadavg()
    try:
        with tempfile.TemporaryDirectory() as work:
            for name in a.cases.split(","):
                text, kw, natoms = CASES[name]
                path = os.path.join(work, f"in.{name}")
                with open(path, "w") as fh:
                    fh.write(text.format(**kw))
                for t in (int(v) for v in a.threads.split(",")):
                    modes = {"both": (True, False), "on": (True,), "off": (False,)}[a.segments]
                    for seg in modes:
                        mdgpu(path, t, work, seg)  # numba cache warm
                    if a.baseline:
                        mdgpu(path, t, work, True, a.baseline)
                    row = {"lammps": [], **{f"mdgpu seg={'on' if s else 'off'}": [] for s in modes}}
                    if a.baseline:
                        row["mdgpu baseline"] = []
                    for _ in range(a.pairs):
                        row["lammps"].append(lammps(path, t, work))
                        for seg in modes:
                            row[f"mdgpu seg={'on' if seg else 'off'}"].append(mdgpu(path, t, work, seg))
                        if a.baseline:
                            row["mdgpu baseline"].append(mdgpu(path, t, work, True, a.baseline))
                    figures[f"{name} threads={t}"] = row
                    lm = statistics.median(row["lammps"])
                    parts = [f"{k} {statistics.median(v):.4f} s (ratio {lm / statistics.median(v):.2f}x)"
                             for k, v in row.items() if k != "lammps"]
                    print(f"{name} ({natoms} atoms, {kw['steps']} steps) threads={t}: LAMMPS "
                          f"{'serial' if t == 1 else f'-sf omp -pk omp {t}'} {lm:.4f} s; " + "; ".join(parts),
                          flush=True)
    finally:
        if busy is not None:
            busy.kill()
    print(f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, {time.strftime('%Y-%m-%d %H:%M')}, "
          f"load average at start {load0}, at end {os.getloadavg()}, competing busy loop: {a.compete}")
    if a.json:
        with open(a.json, "w") as fh:
            json.dump({"figures": figures, "compete": a.compete, "load": [load0, os.getloadavg()]}, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
