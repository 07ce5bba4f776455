"""One run of a sweep, as a Dask task: the script with its variables through
``Simulation.from_lammps`` in the run's own folder, returned as plain data (no numpy, no
Simulation: what travels back to the client must pickle small and cheaply)."""
from __future__ import annotations

import os
import socket
import threading
import time
import traceback

from ..errors import MdgpuError
from ..simulation import Simulation

# A run changes the working directory (the script's output files land in its folder), which
# is per process: runs sharing a worker process take turns. Give workers one thread each.
_CWD_LOCK = threading.Lock()


def _plain(table: dict) -> dict:
    return {k: [float(x) for x in v] for k, v in table.items()}


def run_one(spec: dict) -> dict:
    """Run ``spec["input_text"]`` with ``spec["variables"]`` in ``spec["run_dir"]``.

    Returns {"key", "variables", "status": "ok"|"failed", "error" (one line), "thermo" (the last
    run's columns), "final" (last thermo row, natoms, step), "log", "backend", "host", "pid",
    "wall_s"}. Errors of the run are caught and returned: one bad run never fails the sweep.
    """
    t0 = time.perf_counter()
    run_dir = spec["run_dir"]
    out = {"key": spec["key"], "variables": dict(spec["variables"]), "status": "failed", "error": "",
           "thermo": {}, "final": {}, "log": os.path.join(run_dir, "log.mdgpu"), "backend": spec["backend"],
           "host": socket.gethostname(), "pid": os.getpid(), "wall_s": 0.0}
    with _CWD_LOCK:
        old = os.getcwd()
        try:
            os.makedirs(run_dir, exist_ok=True)
            # One line per start: a task rerun after its worker died shows as a second line.
            with open(os.path.join(run_dir, "attempts"), "a") as fh:
                fh.write(f"{socket.gethostname()} {os.getpid()} {time.time():.3f}\n")
            script = os.path.join(run_dir, "in.run")
            with open(script, "w") as fh:
                fh.write(spec["input_text"])
            os.chdir(run_dir)
            sim = Simulation.from_lammps(script, variables=spec["variables"], backend=spec["backend"],
                                         precision=spec["precision"], threads=spec["threads"],
                                         log=out["log"], progress=False)
            try:
                runs = sim.thermo_runs
                if not runs:
                    raise MdgpuError("the script has no run command: nothing to average")
                out["thermo"] = _plain(runs[-1])
                last = {k: v[-1] for k, v in out["thermo"].items() if v}
                out["final"] = {"thermo": last, "natoms": int(sim.state.natoms), "step": int(sim.step)}
                out["backend"] = f"{sim.backend.name}/{spec['precision']}"
                out["status"] = "ok"
            finally:
                sim.close()
        except MdgpuError as exc:
            out["error"] = str(exc)
        except Exception as exc:  # a bug still ends as this run's error, not the sweep's
            tb = traceback.extract_tb(exc.__traceback__)[-1]
            out["error"] = f"{type(exc).__name__}: {exc} ({os.path.basename(tb.filename)}:{tb.lineno})"
        finally:
            os.chdir(old)
    out["wall_s"] = time.perf_counter() - t0
    return out
