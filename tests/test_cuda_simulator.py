"""Runs every tests/cuda_sim_*.py file under the CUDA simulator, in subprocesses: the simulator
must be switched on before numba.cuda is imported, and compile_ptx (test_cuda_ptx.py) needs it
off, so they cannot share a process with the rest of the suite. The simulator runs each CUDA
thread as Python on one core, so the cases are split into two shards run side by side
(MDGPU_TEST_SHARD in tests/conftest.py keeps every n-th collected test), one per core of the CI
machine. With an empty numba cache on the 2-core CI VM this is the suite's longest test: the
guard is generous on purpose."""
import glob
import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
CASE_FILES = sorted(glob.glob(os.path.join(HERE, "cuda_sim_*.py")))


@pytest.mark.skipif(os.environ.get("NUMBA_ENABLE_CUDASIM") == "1", reason="already under the simulator")
def test_cuda_backend_under_simulator():
    assert len(CASE_FILES) >= 10, CASE_FILES  # every part of the engine brings its cuda cases
    procs = []
    for shard in ("0/2", "1/2"):
        env = dict(os.environ, NUMBA_ENABLE_CUDASIM="1", MDGPU_TEST_SHARD=shard)
        procs.append(subprocess.Popen([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                                       "-o", "addopts=", *CASE_FILES],
                                      env=env, cwd=os.path.dirname(HERE), stdout=subprocess.PIPE,
                                      stderr=subprocess.PIPE, text=True))
    outs = [p.communicate(timeout=3000) for p in procs]
    for p, (out, err) in zip(procs, outs):
        print(out[-20000:])
        assert p.returncode == 0, out[-6000:] + err[-3000:]
