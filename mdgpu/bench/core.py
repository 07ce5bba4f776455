"""Speed against error: mdgpu's backend x precision x timestep (x size) matrix and LAMMPS
(serial, ``-sf opt``, ``-sf omp``) on the same in.lj-type inputs, in one invocation.

Timing: every cell is a fresh child process running ``run WARMUP`` then ``run STEPS``; the
figure is the second run's "Loop time" (warm-up, set-up and JIT excluded). Cells are
interleaved (repeat r runs every cell once before repeat r+1), so the drifts of a shared
machine hit all cells alike; medians and ranges over repeats are reported.

Error: one NVE run per cell at ``err_cells`` (in-process), ``neigh_modify every 1 check yes``:
energy drift (TotEng per atom, linear fit against time, after the first ``skip`` fraction),
mean PE against LAMMPS serial double at the same timestep in units of its statistical
error (block averages, both errors combined), RDF worst-bin deviation (|dg| and z from
``mdgpu.validate.analysis.RDFComparison``, MDAnalysis InterRDF on the dumps). For mixed and
single also the force error against double on one melted configuration.
"""
from __future__ import annotations

import json
import math
import os
import platform
import re
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field

import numpy as np

LOOP_RE = re.compile(r"^Loop time of ([0-9.eE+-]+) on")
LAMMPS_VARIANTS = ("serial", "opt", "omp")

LAMMPS_CHILD = """
import sys
from mdgpu.lammps_engine import new_lammps
lmp = new_lammps(log=sys.argv[1], extra=sys.argv[3:])
lmp.file(sys.argv[2])
lmp.close()
"""


def lj_script(cells, dt, runs, neigh="delay 0 every 20 check no", thermo=0, dump=None, seed=87287):
    """in.lj with ``cells``^3 fcc cells (4 cells^3 atoms), timestep ``dt``, runs of ``runs`` steps."""
    lines = [
        "units lj", "atom_style atomic", "lattice fcc 0.8442",
        f"region box block 0 {cells} 0 {cells} 0 {cells}", "create_box 1 box", "create_atoms 1 box",
        "mass 1 1.0", f"velocity all create 1.44 {seed} loop geom", "pair_style lj/cut 2.5",
        "pair_coeff 1 1 1.0 1.0 2.5", "neighbor 0.3 bin", f"neigh_modify {neigh}", "fix 1 all nve",
        f"timestep {dt}",
    ]
    if thermo:
        lines += [f"thermo {thermo}", "thermo_style custom step temp pe ke etotal press"]
    if dump:
        lines += [f"dump d all custom {dump[0]} {dump[1]} id type x y z", "dump_modify d sort id"]
    lines += [f"run {n}" for n in runs]
    return "\n".join(lines) + "\n"


def last_loop_time(log_path):
    t = None
    with open(log_path) as fh:
        for line in fh:
            m = LOOP_RE.match(line)
            if m:
                t = float(m.group(1))
    if t is None:
        raise RuntimeError(f"no 'Loop time' line in {log_path}")
    return t


def read_lammps_thermo(log_path):
    """Columns of every thermo table in a LAMMPS log, concatenated (duplicate first rows of
    later runs dropped)."""
    cols, rows, header = None, [], None
    with open(log_path) as fh:
        for line in fh:
            w = line.split()
            if w and w[0] == "Step":
                header = w
                cols = cols or w
                continue
            if header is not None:
                if line.startswith("Loop time"):
                    header = None
                    continue
                try:
                    vals = [float(x) for x in w]
                except ValueError:
                    continue
                if len(vals) == len(header) and not (rows and vals[0] == rows[-1][0]):
                    rows.append(vals)
    arr = np.array(rows)
    return {c: arr[:, i] for i, c in enumerate(cols)}


def block_average(x, nblocks=10):
    x = np.asarray(x, dtype=float)
    n = len(x) // nblocks * nblocks
    means = x[len(x) - n:].reshape(nblocks, -1).mean(axis=1)
    return float(means.mean()), float(means.std(ddof=1) / math.sqrt(nblocks))


def _drift_window(step, skip):
    return step >= step[0] + skip * (step[-1] - step[0])


def drift(step, etot, dt, skip=0.2):
    """Slope of TotEng (per atom) against time (tau) after the first ``skip`` of the run."""
    sel = _drift_window(step, skip)
    t, e = step[sel] * dt, etot[sel]
    return float(np.polyfit(t, e, 1)[0])


def drift_error(step, etot, dt, skip=0.2, pieces=4):
    """Error of :func:`drift`: spread of the slopes over ``pieces`` equal parts of its window,
    divided by sqrt(pieces) (the noise is correlated, so the fit's own error would be too small)."""
    parts = np.array_split(np.flatnonzero(_drift_window(step, skip)), pieces)
    slopes = [np.polyfit(step[q] * dt, etot[q], 1)[0] for q in parts]
    return float(np.std(slopes, ddof=1) / math.sqrt(pieces))


@dataclass
class Cell:
    engine: str          # "mdgpu" or "lammps"
    variant: str         # backend (cpu, cuda) or LAMMPS variant (serial, opt, omp)
    precision: str
    dt: float
    cells: int
    times: list = field(default_factory=list)

    @property
    def natoms(self):
        return 4 * self.cells ** 3

    @property
    def label(self):
        if self.engine == "lammps":
            return f"lammps {self.variant}"
        return f"mdgpu {self.variant} {self.precision}"


class Bench:
    def __init__(self, out_dir, threads, repeats, steps, warmup, dts, precisions, backends, sizes,
                 err_cells, err_steps, err_thermo, err_dump, log=print):
        self.out = os.path.abspath(out_dir)
        os.makedirs(self.out, exist_ok=True)
        self.threads, self.repeats, self.steps, self.warmup = threads, repeats, steps, warmup
        self.dts, self.precisions, self.backends, self.sizes = dts, precisions, backends, sizes
        self.err_cells, self.err_steps, self.err_thermo, self.err_dump = err_cells, err_steps, err_thermo, err_dump
        self.log = log
        self.work = tempfile.mkdtemp(prefix="mdgpu-bench-")
        self.notes = []

    # --- timing ------------------------------------------------------------------------
    def _script(self, cells, dt, steps):
        path = os.path.join(self.work, f"in.lj.{cells}.{dt}.{steps}")
        if not os.path.exists(path):
            with open(path, "w") as fh:
                fh.write(lj_script(cells, dt, [self.warmup, steps]))
        return path

    def _steps_for(self, cells):
        # Same work per cell across sizes: about steps * 32000 atom-steps, at least 10 steps.
        return max(10, int(self.steps * 32000 / (4 * cells ** 3))) if len(self.sizes) > 1 else self.steps

    def time_cell(self, cell):
        steps = self._steps_for(cell.cells)
        script = self._script(cell.cells, cell.dt, steps)
        log = os.path.join(self.work, "log.child")
        if cell.engine == "lammps":
            extra = {"serial": [], "opt": ["-sf", "opt"],
                     "omp": ["-sf", "omp", "-pk", "omp", str(self.threads)]}[cell.variant]
            env = dict(os.environ, OMP_NUM_THREADS=str(self.threads if cell.variant == "omp" else 1))
            cmd = [sys.executable, "-c", LAMMPS_CHILD, log, script, *extra]
        else:
            env = dict(os.environ)
            cmd = [sys.executable, "-m", "mdgpu", "run", script, "--backend", cell.variant, "--precision",
                   cell.precision, "--threads", str(self.threads), "--log", log, "--screen", "none"]
        proc = subprocess.run(cmd, env=env, cwd=self.work, capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(f"{cell.label} failed: {proc.stderr.strip()[-500:]}")
        cell.times.append(last_loop_time(log))
        cell.steps = steps

    def timing_cells(self):
        cells = []
        for size in self.sizes:
            for dt in self.dts:
                for v in LAMMPS_VARIANTS:
                    cells.append(Cell("lammps", v, "double", dt, size))
                for b in self.backends:
                    for p in self.precisions:
                        cells.append(Cell("mdgpu", b, p, dt, size))
        return cells

    # --- errors ------------------------------------------------------------------------
    def _err_script(self, dt, dump):
        path = os.path.join(self.work, f"in.err.{dt}.{os.path.basename(dump)}")
        with open(path, "w") as fh:
            fh.write(lj_script(self.err_cells, dt, [self.err_steps], neigh="delay 0 every 1 check yes",
                               thermo=self.err_thermo, dump=(self.err_dump, dump)))
        return path

    def lammps_error_run(self, dt):
        dump = os.path.join(self.work, f"dump.lammps.{dt}")
        log = os.path.join(self.work, f"log.lammps.{dt}")
        script = self._err_script(dt, dump)
        env = dict(os.environ, OMP_NUM_THREADS="1")
        subprocess.run([sys.executable, "-c", LAMMPS_CHILD, log, script], check=True, env=env, cwd=self.work)
        th = read_lammps_thermo(log)
        return {"Step": th["Step"], "TotEng": th["TotEng"], "PotEng": th["PotEng"]}, dump

    def mdgpu_error_run(self, backend, precision, dt):
        from ..simulation import Simulation
        dump = os.path.join(self.work, f"dump.mdgpu.{backend}.{precision}.{dt}")
        script = self._err_script(dt, dump)
        sim = Simulation.from_lammps(script, backend=backend, precision=precision, threads=self.threads)
        sim.close()
        return {k: np.asarray(sim.thermo[k]) for k in ("Step", "TotEng", "PotEng")}, dump

    def force_error(self, backend, precision):
        """|F_prec - F_double| on one melted configuration (200 steps of the error system)."""
        from ..backends import make_backend
        from ..simulation import Simulation
        path = os.path.join(self.work, "in.force")
        with open(path, "w") as fh:
            fh.write(lj_script(self.err_cells, 0.005, [200], neigh="delay 0 every 1 check yes"))
        sim = Simulation.from_lammps(path, backend="cpu", precision="double", threads=self.threads)
        st = sim.state
        fd = st.f.copy()
        be = make_backend(backend, precision, self.threads)
        be.attach(st, sim.tables, sim.neighbor.skin)
        be.build_neighbors(st)
        be.compute_forces(st, False, False)
        be.sync_to_host(st)
        df = np.linalg.norm(st.f - fd, axis=1)
        rms = float(np.sqrt((np.linalg.norm(fd, axis=1) ** 2).mean()))
        sim.close()
        return {"rms_rel": float(np.sqrt((df ** 2).mean())) / rms, "max_rel": float(df.max()) / rms}

    def errors(self):
        """Error figures per (engine, variant, precision, dt)."""
        from ..validate.analysis import RDFComparison
        out = {}
        natoms = 4 * self.err_cells ** 3
        for dt in self.dts:
            self.log(f"  error run: lammps serial double dt={dt}")
            ref, ref_dump = self.lammps_error_run(dt)
            pe_ref, se_ref = block_average(self._half(ref, "PotEng"))
            out[("lammps", "serial", "double", dt)] = {
                "drift": drift(ref["Step"], ref["TotEng"], dt), "pe_mean": pe_ref, "pe_se": se_ref, "pe_z": 0.0,
                "rdf_max_dg": 0.0, "rdf_worst_z": 0.0}
            for b in self.backends:
                for p in self.precisions:
                    self.log(f"  error run: mdgpu {b} {p} dt={dt}")
                    th, dump = self.mdgpu_error_run(b, p, dt)
                    pe, se = block_average(self._half(th, "PotEng"))
                    start = int(self.err_steps * 0.5)
                    rdf = RDFComparison(ref_dump, dump, start, rmax=3.0, nbins=75, nblocks=5).run().results
                    pr = rdf.pairs["1-1"]
                    out[("mdgpu", b, p, dt)] = {
                        "drift": drift(th["Step"], th["TotEng"], dt), "pe_mean": pe, "pe_se": se,
                        "pe_z": abs(pe - pe_ref) / math.hypot(se, se_ref),
                        "rdf_max_dg": float(np.abs(pr.g_b - pr.g_a).max()), "rdf_worst_z": float(rdf.worst_z),
                        "rdf_threshold": float(rdf.threshold)}
        for b in self.backends:
            for p in self.precisions:
                fe = self.force_error(b, p)
                for dt in self.dts:
                    out[("mdgpu", b, p, dt)]["force_err"] = fe
        for v in LAMMPS_VARIANTS[1:]:  # same math as serial up to round-off: same error figures
            for dt in self.dts:
                out[("lammps", v, "double", dt)] = dict(out[("lammps", "serial", "double", dt)])
        self.error_natoms = natoms
        return out

    @staticmethod
    def _half(th, col):
        n = len(th[col])
        return th[col][n // 2:]

    # --- the whole matrix --------------------------------------------------------------
    def run(self):
        t0 = time.perf_counter()
        cells = self.timing_cells()
        # Compile / fill the numba cache once per precision before any timing.
        for b in self.backends:
            for p in self.precisions:
                c = Cell("mdgpu", b, p, self.dts[0], min(self.sizes))
                self.time_cell(c)
        for r in range(self.repeats):
            self.log(f"timing repeat {r + 1}/{self.repeats} ({len(cells)} cells)")
            for c in cells:
                self.time_cell(c)
        errs = self.errors() if self.err_steps > 0 else {}
        self.elapsed = time.perf_counter() - t0
        return self.summarise(cells, errs)

    def summarise(self, cells, errs):
        rows = []
        for c in cells:
            med = statistics.median(c.times)
            best = None
            for v in LAMMPS_VARIANTS:
                lc = next(x for x in cells if x.engine == "lammps" and x.variant == v and x.dt == c.dt
                          and x.cells == c.cells)
                if best is None or statistics.median(lc.times) < statistics.median(best.times):
                    best = lc
            per_rep = [bt / t for bt, t in zip(best.times, c.times)]
            astep = c.natoms * c.steps
            row = {"engine": c.engine, "variant": c.variant, "precision": c.precision, "dt": c.dt,
                   "natoms": c.natoms, "steps": c.steps, "loop_times": c.times, "loop_time_median": med,
                   "matom_steps_per_s": astep / med / 1e6, "timesteps_per_s": c.steps / med,
                   "matom_steps_per_s_range": [astep / max(c.times) / 1e6, astep / min(c.times) / 1e6],
                   "best_lammps": best.variant, "ratio_to_best_lammps": statistics.median(best.times) / med,
                   "ratio_range": [min(per_rep), max(per_rep)]}
            e = errs.get((c.engine, c.variant, c.precision, c.dt))
            if e is not None and c.cells == max(self.sizes):
                row["error"] = e
            rows.append(row)
        return {
            "date": time.strftime("%Y-%m-%d %H:%M"), "machine": machine(), "threads": self.threads,
            "repeats": self.repeats, "warmup_steps": self.warmup,
            "error_run": {"natoms": 4 * self.err_cells ** 3, "steps": self.err_steps, "thermo": self.err_thermo,
                          "dump_every": self.err_dump, "neigh": "every 1 delay 0 check yes",
                          "reference": "LAMMPS serial, double, same dt"},
            "notes": self.notes, "elapsed_s": getattr(self, "elapsed", None), "rows": rows}


def machine():
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}"


def markdown(res):
    er = res["error_run"]
    lines = [f"mdgpu bench, {res['date']}, {res['machine']}, {res['threads']} threads, "
             f"{res['repeats']} interleaved repeats (median [min-max]), warm-up {res['warmup_steps']} steps excluded.",
             (f"Errors from NVE runs of {er['natoms']} atoms x {er['steps']} steps ({er['neigh']}); "
              f"reference: {er['reference']}." if er["steps"] else "Throughput only: no error runs in a size sweep."),
             ""]
    for n in res["notes"]:
        lines.append(f"Note: {n}")
    lines += ["", "| engine | prec | dt | atoms | Matom-step/s | steps/s | x best LAMMPS [range] | "
              "drift /atom/tau | PE z | RDF max dg (z) | force err rms/max |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in res["rows"]:
        name = f"lammps {r['variant']}" if r["engine"] == "lammps" else f"mdgpu {r['variant']}"
        lo, hi = r["matom_steps_per_s_range"]
        e = r.get("error")
        if e:
            fe = e.get("force_err")
            err = (f"{e['drift']:.2e} | {e['pe_z']:.2f} | {e['rdf_max_dg']:.3f} ({e['rdf_worst_z']:.1f}) | "
                   + (f"{fe['rms_rel']:.1e}/{fe['max_rel']:.1e}" if fe and r["precision"] != "double" else "-"))
        else:
            err = "- | - | - | -"
        lines.append(f"| {name} | {r['precision']} | {r['dt']} | {r['natoms']} | {r['matom_steps_per_s']:.2f} "
                     f"[{lo:.2f}-{hi:.2f}] | {r['timesteps_per_s']:.1f} | {r['ratio_to_best_lammps']:.2f} "
                     f"[{r['ratio_range'][0]:.2f}-{r['ratio_range'][1]:.2f}] ({r['best_lammps']}) | {err} |")
    return "\n".join(lines) + "\n"


def plot(res, path):
    from ..plotting import offscreen as plt
    rows = [r for r in res["rows"] if "error" in r]
    if not rows:
        return None
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    markers = {"double": "o", "mixed": "s", "single": "^"}
    for r in rows:
        e = r["error"]
        color = "tab:gray" if r["engine"] == "lammps" else {"cpu": "tab:blue", "cuda": "tab:green"}.get(r["variant"], "k")
        label = (f"LAMMPS {r['variant']}" if r["engine"] == "lammps" else f"mdgpu {r['variant']} {r['precision']}") \
            + f" dt={r['dt']}"
        m = "D" if r["engine"] == "lammps" else markers[r["precision"]]
        fill = "none" if r["dt"] != min(x["dt"] for x in rows) else color
        x = r["matom_steps_per_s"]
        axes[0].scatter([x], [max(abs(e["drift"]), 1e-9)], marker=m, edgecolors=color, facecolors=fill, s=60)
        axes[0].annotate(label, (x, max(abs(e["drift"]), 1e-9)), fontsize=6, xytext=(3, 3), textcoords="offset points")
        axes[1].scatter([x], [max(e["pe_z"], 1e-3)], marker=m, edgecolors=color, facecolors=fill, s=60)
        axes[1].annotate(label, (x, max(e["pe_z"], 1e-3)), fontsize=6, xytext=(3, 3), textcoords="offset points")
    axes[0].set_yscale("log")
    axes[0].set_ylabel("|NVE drift| (TotEng per atom per tau)")
    axes[1].set_yscale("log")
    axes[1].set_ylabel("|mean PE - LAMMPS double| / stat. error")
    for ax in axes:
        ax.set_xlabel(f"throughput, Matom-step/s ({rows[0]['natoms']} atoms, {res['threads']} threads)")
        ax.grid(True, which="both", alpha=0.3)
    fig.suptitle(f"mdgpu bench: speed against error ({res['date']}; filled: smallest dt; LAMMPS: diamonds)",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def size_plot(res, path):
    from ..plotting import offscreen as plt
    fig, ax = plt.subplots(figsize=(6, 4.5))
    labels = sorted({(r["engine"], r["variant"], r["precision"]) for r in res["rows"]})
    dt = min(r["dt"] for r in res["rows"])
    for lab in labels:
        pts = sorted((r["natoms"], r["matom_steps_per_s"]) for r in res["rows"]
                     if (r["engine"], r["variant"], r["precision"]) == lab and r["dt"] == dt)
        ax.plot(*zip(*pts), marker="o", label=" ".join(lab if lab[0] == "mdgpu" else lab[:2]))
    ax.set_xscale("log")
    ax.set_xlabel("atoms")
    ax.set_ylabel("Matom-step/s")
    ax.legend(fontsize=7)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def long_drift_plot(series, dt, path):
    """TotEng per atom minus its start against time (tau), one line per precision.

    ``series``: {precision: (steps, etotal)}."""
    from ..plotting import offscreen as plt
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for p, (step, e) in series.items():
        ax.plot(np.asarray(step) * dt, np.asarray(e) - e[0], lw=0.8, label=p)
    ax.set_xlabel("time (tau)")
    ax.set_ylabel("TotEng - TotEng(0) per atom (epsilon)")
    ax.set_title(f"NVE, 4000 atoms, dt {dt:g}")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def write(res, out_dir, sweep=False):
    with open(os.path.join(out_dir, "bench.json"), "w") as fh:
        json.dump(res, fh, indent=1)
    md = markdown(res)
    with open(os.path.join(out_dir, "bench.md"), "w") as fh:
        fh.write(md)
    if sweep:
        size_plot(res, os.path.join(out_dir, "bench_sizes.png"))
    else:
        plot(res, os.path.join(out_dir, "bench.png"))
    return md
