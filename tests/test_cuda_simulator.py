"""Runs every tests/cuda_sim_*.py file under the CUDA simulator, in subprocesses: the simulator
must be switched on before numba.cuda is imported, and compile_ptx (test_cuda_ptx.py) needs it
off, so they cannot share a process with the rest of the suite. The simulator runs each CUDA
thread as Python on one core, so the cases are split into SHARDS subprocesses (MDGPU_TEST_SHARD in
tests/conftest.py keeps every n-th collected test), one test each, which pytest-xdist spreads over
the CI machine's cores beside the rest of the suite (tests/conftest.py puts them first so they
start at once). With an empty numba cache these are the suite's longest tests: the guard is
generous on purpose."""
import glob
import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
CASE_FILES = sorted(glob.glob(os.path.join(HERE, "cuda_sim_*.py")))


SHARDS = 4


@pytest.mark.skipif(os.environ.get("NUMBA_ENABLE_CUDASIM") == "1", reason="already under the simulator")
@pytest.mark.parametrize("shard", range(SHARDS))
@pytest.mark.cudasim
@pytest.mark.long_first
def test_cuda_backend_under_simulator(shard):
    assert len(CASE_FILES) >= 10, CASE_FILES  # every part of the engine brings its cuda cases
    env = dict(os.environ, NUMBA_ENABLE_CUDASIM="1", MDGPU_TEST_SHARD=f"{shard}/{SHARDS}")
    env.pop("PYTEST_XDIST_WORKER", None)
    proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "no:xdist",
                           "-o", "addopts=", *CASE_FILES],
                          env=env, cwd=os.path.dirname(HERE), capture_output=True, text=True, timeout=3000)
    print(proc.stdout[-20000:])
    assert proc.returncode == 0, proc.stdout[-6000:] + proc.stderr[-3000:]
