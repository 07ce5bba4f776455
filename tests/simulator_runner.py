"""Background runs of the CUDA-simulator cases (tests/cuda_sim_*.py) for test_cuda_simulator.py.

The simulator must be switched on before numba.cuda is imported and compile_ptx needs it off,
so the cases run in their own processes; the simulator is single-threaded Python, so they are
split into SHARDS processes (MDGPU_TEST_SHARD keeps every n-th collected case). They start
when collection ends with the test that checks them selected (tests/conftest.py) and run
beside the rest of the suite; the test, collected last, waits for them. Under pytest-xdist every worker
collects the test: the first one to create the run directory (O_EXCL on its marker) starts
the shards, keyed by the xdist controller's pid, and whichever worker runs the test reads
their results from files.
"""
from __future__ import annotations

import glob
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ALL_CASE_FILES = sorted(glob.glob(os.path.join(HERE, "cuda_sim_*.py")))
# MDGPU_SIM_CASES=a.py,b.py runs only those case files (development); CI runs them all
CASE_FILES = ([os.path.join(HERE, f) for f in os.environ["MDGPU_SIM_CASES"].split(",")]
              if os.environ.get("MDGPU_SIM_CASES") else ALL_CASE_FILES)
SHARDS = 2


def run_dir() -> str:
    """One directory per test session: the xdist controller's pid (or this process's) and its
    start time, so a reused pid never finds an old session's results."""
    pid = os.getppid() if os.environ.get("PYTEST_XDIST_WORKER") else os.getpid()
    try:
        with open(f"/proc/{pid}/stat") as fh:
            started = fh.read().rsplit(")", 1)[1].split()[19]
    except (OSError, IndexError):
        started = "0"
    return os.path.join(tempfile.gettempdir(), f"mdgpu-cudasim-{pid}-{started}")


def start() -> None:
    """Start the shards once per session (a no-op in every later caller)."""
    d = run_dir()
    os.makedirs(d, exist_ok=True)
    try:
        os.close(os.open(os.path.join(d, "started"), os.O_CREAT | os.O_EXCL | os.O_WRONLY))
    except FileExistsError:
        return
    root = os.path.dirname(HERE)
    for shard in range(SHARDS):
        env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTEST_XDIST", "PYTEST_CURRENT"))}
        env.update(NUMBA_ENABLE_CUDASIM="1", MDGPU_TEST_SHARD=f"{shard}/{SHARDS}")
        out = os.path.join(d, f"shard{shard}.out")
        rc = os.path.join(d, f"shard{shard}.rc")
        cmd = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "no:xdist", "-o", "addopts=",
               *CASE_FILES]
        # the exit status goes to a file last: its presence says the shard is done
        wrapper = ("import subprocess, sys, os\n"
                   f"with open({out!r}, 'w') as fh:\n"
                   f"    r = subprocess.run({cmd!r}, stdout=fh, stderr=subprocess.STDOUT, cwd={root!r})\n"
                   f"tmp = {rc!r} + '.tmp'\n"
                   "open(tmp, 'w').write(str(r.returncode))\n"
                   f"os.replace(tmp, {rc!r})\n")
        subprocess.Popen([sys.executable, "-c", wrapper], env=env, cwd=root, start_new_session=True,
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def results(timeout: float = 3000.0) -> list[tuple[int, str]]:
    """(exit status, output) of every shard, waiting for them."""
    start()  # when the test was selected without its collection hook (it starts them then)
    d = run_dir()
    deadline = time.monotonic() + timeout
    out = []
    for shard in range(SHARDS):
        rc = os.path.join(d, f"shard{shard}.rc")
        while not os.path.exists(rc):
            if time.monotonic() > deadline:
                raise TimeoutError(f"CUDA-simulator shard {shard} did not finish in {timeout:.0f} s")
            time.sleep(1.0)
        with open(rc) as fh:
            status = int(fh.read())
        with open(os.path.join(d, f"shard{shard}.out")) as fh:
            out.append((status, fh.read()))
    return out
