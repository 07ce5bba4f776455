"""Every tests/cuda_sim_*.py file under the CUDA simulator, in background processes started when
this test is collected (tests/simulator_runner.py: the simulator must be on before numba.cuda is
imported and compile_ptx needs it off, so the cases cannot share a process with the rest of
the suite); this test, collected last, waits for them and fails with their output. With an
empty numba cache these are the suite's longest runs: the guard is generous on purpose."""
import os

import pytest

import simulator_runner


@pytest.mark.skipif(os.environ.get("NUMBA_ENABLE_CUDASIM") == "1", reason="already under the simulator")
@pytest.mark.cudasim
def test_cuda_backend_under_simulator():
    assert len(simulator_runner.ALL_CASE_FILES) >= 10, simulator_runner.ALL_CASE_FILES  # every part brings its cases
    for status, out in simulator_runner.results():
        print(out[-20000:])
        assert status == 0, out[-8000:]
        assert " passed" in out.splitlines()[-1], out[-2000:]
