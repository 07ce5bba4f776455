"""``python -m validation.npt_long [--out DIR] [--equil N] [--steps N] [--only compare|eos]``

Two checks of fix npt on a long run of a Lennard-Jones liquid (``inputs/in.npt_long``: fcc
melted from 3.0 and held by Nose-Hoover chains + MTK iso barostat, Tdamp 0.5, Pdamp 5.0,
dt 0.005), each engine on one thread:

- compare (issue 14, acceptance 2): 4000 atoms, rc 2.5 + tail, T* 1.5, P* 2.0, in mdgpu (cpu
  backend, double) and in LAMMPS (its Python module, serial), at the same time in two child
  processes. Mean density and enthalpy of the production run with block-averaged standard
  errors; pass when |a - b| <= 3 sqrt(ea^2 + eb^2). Econserve drift (linear fit, per atom
  per tau) of both is reported; it is judged as the validation suite judges it:
  |mdgpu| <= max(3 |LAMMPS|, 1e-4).
- eos (acceptance 3): mdgpu alone, 2048 atoms, rc 4.0 + tail (the full potential to the
  accuracy of the tail term), T* 1.0, P* 1.0 (liquid, below T_c 1.31): the mean density
  against Johnson-Zollweg-Gubbins 1993 and Kolafa-Nezbeda 1994 (validation/lj_eos.py).

Writes DIR/npt_long.json and, unless --no-write, validation/npt_long.md.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from mdgpu.validate.analysis import block_average, drift

from . import lj_eos
from .__main__ import versions

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
INPUT = os.path.join(ROOT, "inputs", "in.npt_long")
RESULTS = os.path.join(ROOT, "validation", "npt_long.md")
K = 3.0
NBLOCKS = 10
DT = 0.005

COMPARE = {"cells": 10, "T": 1.5, "P": 2.0, "rc": 2.5}
EOS = {"cells": 8, "T": 1.0, "P": 1.0, "rc": 4.0}

MDGPU_CHILD = """
import sys, json
import mdgpu
path, log, variables = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])
mdgpu.Simulation.from_lammps(path, variables=variables, backend="cpu", threads=1, log=log).close()
"""
LAMMPS_CHILD = """
import sys, json
from mdgpu.lammps_engine import new_lammps
path, log, variables = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])
extra = []
for k, v in variables.items():
    extra += ["-var", k, str(v)]
lmp = new_lammps(log=log, extra=extra)
lmp.file(path)
lmp.close()
"""


def _start(child, log, variables, out):
    env = dict(os.environ, OMP_NUM_THREADS="1", NUMBA_NUM_THREADS="1", PYTHONPATH=ROOT)
    err = open(log + ".stderr", "w")
    proc = subprocess.Popen([sys.executable, "-c", child, INPUT, log, json.dumps(variables)], cwd=out, env=env,
                            stdout=subprocess.DEVNULL, stderr=err)
    return proc, err, time.perf_counter()


def _finish(proc, err, t0, log):
    rc = proc.wait()
    return _check(proc, err, log, rc, time.perf_counter() - t0)


def _check(proc, err, log, rc, wall):
    err.close()
    if rc != 0:
        raise SystemExit(f"{log}: child failed ({rc}): " + open(err.name).read()[-2000:])
    return wall


def production(log):
    """Thermo columns of the last run in a LAMMPS-format log (the production run)."""
    from mdgpu.lammps_engine import import_lammps
    import_lammps()
    from lammps.formats import LogFile
    run = LogFile(log).runs[-1]
    return {k: np.asarray(v, dtype=float) for k, v in run.items()}


def stats(run, natoms):
    out = {}
    for col in ("Density", "Enthalpy", "Temp", "Press"):
        mean, err, _ = block_average(run[col], NBLOCKS)
        out[col] = (mean, err)
    # block errors at 5 and 20 blocks too: a plateau says the blocks are longer than the
    # correlation time (the volume oscillates with period ~ Pdamp)
    out["Density_err_5_20"] = (block_average(run["Density"], 5)[1], block_average(run["Density"], 20)[1])
    slope, se = drift(run, run["Step"][0], DT)
    out["drift"] = (slope, se)
    out["samples"] = int(len(run["Step"]))
    out["natoms"] = natoms
    return out


def compare(out, equil, steps):
    v = dict(COMPARE, equil=equil, steps=steps)
    logs = {who: os.path.join(out, f"log.{who}") for who in ("mdgpu", "lammps")}
    started = {"mdgpu": _start(MDGPU_CHILD, logs["mdgpu"], v, out),
               "lammps": _start(LAMMPS_CHILD, logs["lammps"], v, out)}
    walls = {}
    while len(walls) < len(started):  # each child's own wall time, whichever ends first
        for who, (proc, err, t0) in started.items():
            if who not in walls and proc.poll() is not None:
                walls[who] = _check(proc, err, logs[who], proc.returncode, time.perf_counter() - t0)
        time.sleep(0.5)
    natoms = 4 * COMPARE["cells"] ** 3
    res = {who: stats(production(logs[who]), natoms) for who in logs}
    rows = []
    ok = True
    for col in ("Density", "Enthalpy"):
        (a, ea), (b, eb) = res["lammps"][col], res["mdgpu"][col]
        z = abs(a - b) / math.hypot(ea, eb)
        ok = ok and z <= K
        rows.append((col, a, ea, b, eb, z))
    dl, dm = res["lammps"]["drift"][0], res["mdgpu"]["drift"][0]
    drift_ok = abs(dm) <= max(3.0 * abs(dl), 1e-4)
    return {"variables": v, "walls": walls, "stats": res, "rows": rows, "pass": bool(ok and drift_ok),
            "drift_pass": bool(drift_ok)}


def eos(out, equil, steps):
    v = dict(EOS, equil=equil, steps=steps)
    log = os.path.join(out, "log.mdgpu.eos")
    wall = _finish(*_start(MDGPU_CHILD, log, v, out), log)
    st = stats(production(log), 4 * EOS["cells"] ** 3)
    rho, err = st["Density"]
    t, p = EOS["T"], EOS["P"]
    ref = {"JZG 1993": lj_eos.density_at(lj_eos.pressure_jzg, p, t),
           "KN 1994": lj_eos.density_at(lj_eos.pressure_kn, p, t)}
    z = {name: abs(rho - r) / err for name, r in ref.items()}
    return {"variables": v, "wall": wall, "stats": st, "eos": ref, "z": z,
            "pass": bool(min(z.values()) <= K), "pass_both": bool(max(z.values()) <= K)}


def markdown(vers, cmp_res, eos_res, command):
    L = [f"Run {vers['date']} on {vers['machine']} (shared with other jobs), LAMMPS {vers['lammps']}, "
         f"mdgpu {vers['mdgpu']}, numba {vers['numba']}; each engine on one thread; command `{command}`.", ""]
    if cmp_res:
        v, s = cmp_res["variables"], cmp_res["stats"]
        L += [f"### mdgpu vs LAMMPS, {s['mdgpu']['natoms']} atoms, T* {v['T']}, P* {v['P']}, rc {v['rc']} + tail, "
              f"{v['equil']} + {v['steps']} steps (production sampled every 10 steps, {NBLOCKS} blocks)", "",
              "| quantity | LAMMPS | mdgpu | diff / sigma | verdict (k = 3) |", "|---|---|---|---|---|"]
        for col, a, ea, b, eb, z in cmp_res["rows"]:
            verdict = "pass" if z <= K else "FAIL"
            L.append(f"| {col} | {a:.5f} ± {ea:.1e} | {b:.5f} ± {eb:.1e} | {z:.2f} | {verdict} |")
        for col in ("Temp", "Press"):
            (a, ea), (b, eb) = s["lammps"][col], s["mdgpu"][col]
            L.append(f"| {col} (not judged) | {a:.5f} ± {ea:.1e} | {b:.5f} ± {eb:.1e} | "
                     f"{abs(a - b) / math.hypot(ea, eb):.2f} | - |")
        dl, dm = s["lammps"]["drift"], s["mdgpu"]["drift"]
        L += ["", f"Econserve drift (eps/atom/tau, linear fit over the production run): LAMMPS {dl[0]:.2e} ± "
              f"{dl[1]:.1e}, mdgpu {dm[0]:.2e} ± {dm[1]:.1e} ({'pass' if cmp_res['drift_pass'] else 'FAIL'}: "
              "|mdgpu| <= max(3 |LAMMPS|, 1e-4)). Density block error with 5 / 20 blocks: LAMMPS "
              f"{s['lammps']['Density_err_5_20'][0]:.1e} / {s['lammps']['Density_err_5_20'][1]:.1e}, mdgpu "
              f"{s['mdgpu']['Density_err_5_20'][0]:.1e} / {s['mdgpu']['Density_err_5_20'][1]:.1e}. Wall time "
              f"(both at once): LAMMPS {cmp_res['walls']['lammps']:.0f} s, mdgpu {cmp_res['walls']['mdgpu']:.0f} s.",
              ""]
    if eos_res:
        v, s = eos_res["variables"], eos_res["stats"]
        rho, err = s["Density"]
        L += [f"### Equation of state, mdgpu alone, {s['natoms']} atoms, T* {v['T']}, P* {v['P']}, rc {v['rc']} + "
              f"tail (pair_modify tail yes), {v['equil']} + {v['steps']} steps, dt {DT}", "",
              f"mdgpu mean density {rho:.5f} ± {err:.1e} (mean T {s['Temp'][0]:.4f}, mean P {s['Press'][0]:.4f}).", "",
              "| EOS | rho* at (T*, P*) | diff / sigma_MD |", "|---|---|---|"]
        for name, r in eos_res["eos"].items():
            L.append(f"| {name} | {r:.5f} | {eos_res['z'][name]:.2f} |")
        spread = abs(eos_res["eos"]["JZG 1993"] - eos_res["eos"]["KN 1994"])
        L += ["", f"The two fits differ by {spread:.1e} in density here, which is the scale of the EOS's own "
              "error; the verdict is " + ("pass against both" if eos_res["pass_both"] else
                                          ("pass against one fit only" if eos_res["pass"] else "FAIL")) +
              " at k = 3 with the simulation's error alone. Not corrected: the O(dt^2) bias of dt 0.005 "
              "and the tail term's assumption g(r) = 1 beyond 4 sigma.", ""]
    return "\n".join(L)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=None)
    ap.add_argument("--equil", type=int, default=5000)
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--only", choices=("compare", "eos"), default=None)
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args(argv)
    out = args.out or tempfile.mkdtemp(prefix="npt_long_")
    os.makedirs(out, exist_ok=True)
    vers = versions()
    cmp_res = compare(out, args.equil, args.steps) if args.only in (None, "compare") else None
    eos_res = eos(out, args.equil, args.steps) if args.only in (None, "eos") else None
    with open(os.path.join(out, "npt_long.json"), "w") as fh:
        json.dump({"versions": vers, "compare": cmp_res, "eos": eos_res}, fh, indent=1, default=float)
    command = "python -m validation.npt_long" + "".join(f" {a}" for a in (argv if argv is not None else sys.argv[1:]))
    text = markdown(vers, cmp_res, eos_res, command)
    print(text)
    if not args.no_write:
        with open(RESULTS, "a") as fh:
            fh.write("\n" + text)
    ok = all(r["pass"] for r in (cmp_res, eos_res) if r)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
