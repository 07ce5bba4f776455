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
    # Two shards in parallel (MDGPU_TEST_SHARD, tests/conftest.py): every case runs in one of them.
    procs = []
    for shard in ("0/2", "1/2"):
        env = dict(os.environ, NUMBA_ENABLE_CUDASIM="1", MDGPU_TEST_SHARD=shard)
        procs.append(subprocess.Popen([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                                       os.path.join(HERE, "cuda_sim_cases.py")],
                                      env=env, cwd=os.path.dirname(HERE), stdout=subprocess.PIPE,
                                      stderr=subprocess.PIPE, text=True))
    outs = [p.communicate(timeout=2400) for p in procs]
    for p, (out, err) in zip(procs, outs):
        print(out[-20000:])
        assert p.returncode == 0, out[-6000:] + err[-3000:]
