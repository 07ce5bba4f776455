"""Access to the reference engine, the PyPI ``lammps`` module.

The wheel's ``liblammps.so`` needs ``libmpi.so.12``, which ``lammps[mpi]`` installs into the
environment's ``lib/`` - a directory the dynamic loader does not search. Loading it first
by absolute path (RTLD_GLOBAL) lets ``liblammps.so`` resolve it, with no LD_LIBRARY_PATH.
"""
from __future__ import annotations

import ctypes
import glob
import os
import sys

from .errors import MdgpuError

_loaded = False


def _preload_mpi() -> None:
    global _loaded
    if _loaded:
        return
    candidates = []
    for prefix in dict.fromkeys([sys.prefix, sys.exec_prefix, sys.base_prefix]):
        candidates += sorted(glob.glob(os.path.join(prefix, "lib", "libmpi.so.12*")))
    for path in candidates:
        try:
            ctypes.CDLL(path, mode=ctypes.RTLD_GLOBAL)
            _loaded = True
            return
        except OSError:
            continue
    _loaded = True  # a system MPI may still satisfy the loader


def import_lammps():
    """Return the ``lammps`` module, ready to create instances."""
    _preload_mpi()
    try:
        import lammps
    except ImportError as exc:
        raise MdgpuError(f"running LAMMPS needs the lammps Python module, which is not installed ({exc}): "
                         "pip install 'mdgpu[lammps]'") from None
    return lammps


def new_lammps(screen: bool = False, log: str | None = None, extra=()):
    """A fresh LAMMPS instance (quiet by default)."""
    lammps = import_lammps()
    args = ["-nocite", "-log", log or "none"]
    if not screen:
        args += ["-screen", "none"]
    args += list(extra)
    try:
        return lammps.lammps(cmdargs=args)
    except OSError as exc:
        raise MdgpuError(f"cannot load the LAMMPS library: {exc}") from None


# --- LAMMPS itself, under MPI: ``mdgpu run INPUT --engine lammps`` ---------------------------
SUFFIXES = {"omp": ["-sf", "omp"], "gpu": ["-sf", "gpu"], "kk": ["-sf", "kk", "-k", "on"], "opt": ["-sf", "opt"]}


def _tool(name: str, given: str | None = None) -> str:
    """``given``, else ``name`` next to this Python (the environment's LAMMPS/MPICH), else on PATH."""
    import shutil
    if given:
        path = given if os.sep in given else shutil.which(given)
        if not path or not os.access(path, os.X_OK):
            raise MdgpuError(f"cannot run {given}: not an executable")
        return path
    local = os.path.join(os.path.dirname(sys.executable), name)
    if os.access(local, os.X_OK):
        return local
    found = shutil.which(name)
    if not found:
        raise MdgpuError(f"cannot find {name} (install lammps[mpi] or pass --lmp PATH)")
    return found


def lammps_command(input_path, nprocs=1, lmp=None, suffix=None, variables=None, log="log.lammps",
                   screen=True, mpiexec=None) -> list[str]:
    """The command line ``[mpiexec -n N] lmp -in INPUT -log LOG [-sf ...] [-var NAME VALUE...]``."""
    if nprocs < 1:
        raise MdgpuError("--np must be at least 1")
    if suffix is not None and suffix not in SUFFIXES:
        raise MdgpuError(f"unknown -sf {suffix!r}; choose from {', '.join(SUFFIXES)}")
    cmd = [_tool("lmp", lmp), "-in", input_path, "-log", log or "none", "-nocite"]
    if not screen:
        cmd += ["-screen", "none"]
    cmd += SUFFIXES.get(suffix, [])
    for name, values in (variables or {}).items():
        values = list(values) if isinstance(values, (list, tuple)) else [str(values)]
        cmd += ["-var", name] + [str(v) for v in values]
    if nprocs > 1:
        cmd = [_tool("mpiexec", mpiexec), "-n", str(nprocs)] + cmd
    return cmd


def read_log_thermo(path: str) -> list[dict]:
    """Every thermo table of a LAMMPS (or mdgpu) log: one {column: [printed strings]} per run.

    Tables start at a header line whose first word is Step and end at "Loop time"; a line
    that is not a row (a warning between rows) is skipped."""
    runs, header, rows = [], None, []
    with open(path, errors="replace") as fh:
        for line in fh:
            w = line.split()
            if w and w[0] == "Step" and len(w) > 1 and not any(c.isdigit() for c in w[1][:1]):
                header, rows = w, []
                continue
            if header is None:
                continue
            if line.startswith("Loop time") or line.startswith("ERROR"):
                runs.append({c: [r[i] for r in rows] for i, c in enumerate(header)})
                header = None
                continue
            if len(w) == len(header):
                try:
                    [float(x) for x in w]
                except ValueError:
                    continue
                rows.append(w)
    if header is not None:  # a log cut off mid-run: keep the rows it has
        runs.append({c: [r[i] for r in rows] for i, c in enumerate(header)})
    return runs


class LammpsRun:
    """What ``run_lammps`` hands back, in the shape of a Simulation's results: ``thermo_runs``
    (one {column: array} per run), ``thermo`` (all runs, each step once), ``ids``,
    ``positions`` (N x 3, id order, wrapped) and ``image`` from the final ``write_data``."""

    def __init__(self, returncode, log, data, command):
        import numpy as np
        from .simulation import ThermoTable
        self.returncode, self.log, self.data, self.command = returncode, log, data, command
        self.thermo_runs = [{k: np.array(v, dtype=float) for k, v in t.items()} for t in read_log_thermo(log)] \
            if log and os.path.exists(log) else []
        self.thermo = ThermoTable()
        for k, t in enumerate(self.thermo_runs):
            drop = 1 if k and len(t.get("Step", ())) and self.thermo.get("Step") is not None \
                and len(self.thermo["Step"]) and t["Step"][0] == self.thermo["Step"][-1] else 0
            for c, v in t.items():
                self.thermo[c] = np.concatenate([self.thermo.get(c, np.zeros(0)), v[drop:]])
        self.ids = self.positions = self.image = None
        if data and os.path.exists(data):
            from .lammps.data_file import read_data_file
            d = read_data_file(data)
            order = np.argsort(d.ids)
            self.ids, self.positions = d.ids[order], d.x[order]
            self.image = d.image[order] if d.image is not None else None

    def summary(self) -> str:
        """One paragraph: exit status, runs and rows, the last thermo row, the files."""
        lines = [f"LAMMPS exit status {self.returncode}: {len(self.thermo_runs)} run(s), "
                 f"{len(self.thermo.get('Step', ()))} thermo rows"]
        if self.thermo_runs and len(self.thermo.get("Step", ())):
            lines.append("last row: " + "  ".join(f"{c} {self.thermo[c][-1]:.8g}" for c in self.thermo))
        if self.positions is not None:
            lines.append(f"final positions of {len(self.ids)} atoms: {self.data}")
        lines.append(f"log: {self.log}")
        return "\n".join(lines)


def run_lammps(input_path, nprocs=1, lmp=None, suffix=None, variables=None, log="log.lammps", data="final.data",
               screen=True, echo=None) -> LammpsRun:
    """Run the script in LAMMPS (``mpiexec -n nprocs lmp``), streaming its screen output to
    ``echo`` (default stdout; nothing when ``screen`` is False), then ``write_data data``
    (None: skip) for the final positions. Returns a LammpsRun (``returncode`` != 0: it failed)."""
    import subprocess
    import tempfile
    if not os.path.isfile(input_path):
        raise MdgpuError(f"cannot open input script {input_path}: no such file")
    script = os.path.abspath(input_path)
    with tempfile.TemporaryDirectory(prefix="mdgpu-lmp-") as tmp:
        if data:
            # The script runs as an include of a two-line driver, so its own text stays as is.
            driver = os.path.join(tmp, "in.driver")
            with open(driver, "w") as fh:
                fh.write(f'include "{script}"\nwrite_data "{os.path.abspath(data)}"\n')
            script = driver
        cmd = lammps_command(script, nprocs, lmp, suffix, variables, log, screen)
        out = echo or (lambda s: print(s, end="", flush=True))
        try:
            proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, bufsize=1)
        except OSError as exc:
            raise MdgpuError(f"cannot start {cmd[0]}: {exc.strerror}") from None
        for line in proc.stdout:
            if screen:
                out(line)
        rc = proc.wait()
    return LammpsRun(rc, log if log and log != "none" else None, data if rc == 0 else None, cmd)


# --- --check N: the first N steps in both engines, row for row ------------------------------
CHECK_RTOL = 1e-6  # printed rows carry 8 digits; two engines that mean the same agree far closer


def check_script_text(text: str, nsteps: int) -> str:
    """The script up to its first ``run``, with that run cut to at most ``nsteps`` steps and
    thermo output on every step (the comparison sees each step, not only the run's ends)."""
    if nsteps < 1:
        raise MdgpuError("--check needs at least 1 step")
    out = []
    for line in text.splitlines():
        words = line.split("#", 1)[0].split()
        if words[:1] == ["run"] and len(words) >= 2:
            count = words[1]
            rest = " ".join(words[2:])
            # LAMMPS and mdgpu formulas both know comparisons (not min()): min(count, nsteps).
            out.append(f'variable mdgpu_check_n equal "({count}<{nsteps})*({count})+({count}>={nsteps})*{nsteps}"')
            out.append("thermo 1")
            out.append(f"run ${{mdgpu_check_n}} {rest}".rstrip())
            return "\n".join(out) + "\n"
        out.append(line)
    raise MdgpuError("--check: the script has no run command")


def first_difference(ref: dict, test: dict, rtol=CHECK_RTOL):
    """None when the tables agree, else (row index, [differing columns]) of the first row that
    does not (a missing column or row counts as a difference)."""
    cols = list(ref)
    if list(test) != cols:
        return 0, sorted(set(cols) ^ set(test))
    n_ref, n_test = len(ref[cols[0]]), len(test[cols[0]])
    for i in range(max(n_ref, n_test)):
        if i >= n_ref or i >= n_test:
            return i, cols
        bad = [c for c in cols
               if abs(float(ref[c][i]) - float(test[c][i])) > rtol * max(abs(float(ref[c][i])), abs(float(test[c][i])))]
        if bad:
            return i, bad
    return None


def check_engines(input_path, nsteps, variables=None, mdgpu_variables=None, backend="cpu", precision="double",
                  threads=None, nprocs=1, lmp=None, suffix=None):
    """Run the first ``nsteps`` steps of the script (see check_script_text) in LAMMPS, with the
    same command line as the real run, and in mdgpu. Returns (True, one line) when every
    thermo row agrees to CHECK_RTOL, else (False, [one line, LAMMPS's row, mdgpu's row]).
    ``mdgpu_variables`` override ``variables`` for mdgpu only (to plant a difference)."""
    import tempfile
    from .simulation import Simulation
    with open(input_path) as fh:
        text = check_script_text(fh.read(), nsteps)
    with tempfile.TemporaryDirectory(prefix="mdgpu-check-") as tmp:
        # Both engines run in the current directory: the script's relative file names
        # (read_data, include) resolve as in the real run.
        path = os.path.join(tmp, "in.check")
        with open(path, "w") as fh:
            fh.write(text)
        ref = run_lammps(path, nprocs, lmp, suffix, variables, log=os.path.join(tmp, "log.lammps"), data=None,
                         screen=False)
        if ref.returncode != 0 or not ref.thermo_runs:
            tail = open(ref.log).read().strip().splitlines()[-1:] if ref.log and os.path.exists(ref.log) else []
            return False, [f"--check {nsteps}: LAMMPS failed on the first steps (exit {ref.returncode})"] + tail
        mvars = {**(variables or {}), **(mdgpu_variables or {})}
        mlog = os.path.join(tmp, "log.mdgpu")
        try:
            Simulation.from_lammps(path, variables=mvars, backend=backend, precision=precision,
                                   threads=threads, log=mlog, progress=False).close()
        except MdgpuError as exc:
            return False, [f"--check {nsteps}: mdgpu cannot run the script: {exc}"]
        ours = read_log_thermo(mlog)
        theirs = read_log_thermo(ref.log)
    a, b = theirs[-1], ours[-1] if ours else {}
    diff = first_difference(a, b)
    if diff is None:
        return True, f"--check {nsteps}: LAMMPS and mdgpu agree on {len(a['Step'])} thermo rows (rtol {CHECK_RTOL:g})"
    i, cols = diff

    def row(t):
        return " ".join(f"{c} {t[c][i]}" for c in t) if t and i < len(next(iter(t.values()))) else "(no row)"
    step = a["Step"][i] if i < len(a.get("Step", ())) else "?"
    return False, [f"--check {nsteps}: LAMMPS and mdgpu disagree at step {step} ({', '.join(cols)}): "
                   "the script does not mean the same in both engines",
                   f"  LAMMPS: {row(a)}", f"  mdgpu:  {row(b)}"]
