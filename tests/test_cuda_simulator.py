"""Runs tests/cuda_sim_cases.py under the CUDA simulator in a subprocess: the simulator must
be switched on before numba.cuda is imported, and compile_ptx (test_cuda_ptx.py) needs it
off, so the two cannot share a process. With an empty numba cache on the 2-core CI VM the cases take
12-15 minutes (the simulator runs every thread as Python): the guard is generous on purpose."""
import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))


@pytest.mark.skipif(os.environ.get("NUMBA_ENABLE_CUDASIM") == "1", reason="already under the simulator")
def test_cuda_backend_under_simulator():
    env = dict(os.environ, NUMBA_ENABLE_CUDASIM="1")
    proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                           os.path.join(HERE, "cuda_sim_cases.py")],
                          env=env, cwd=os.path.dirname(HERE), capture_output=True, text=True, timeout=2400)
    print(proc.stdout[-20000:])
    assert proc.returncode == 0, proc.stdout[-6000:] + proc.stderr[-3000:]
