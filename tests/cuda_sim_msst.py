"""fix msst on the cuda backend under the CUDA simulator: refused at the run's set-up with a
one-line NotSupportedError (its per-atom exponential velocity update has no device primitive;
the fix runs on the reference and cpu backends). Collected by test_cuda_simulator.py."""
import os

import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402
from mdgpu.errors import NotSupportedError  # noqa: E402

TINY = """
units metal
lattice fcc 5.3589
region box block 0 2 0 2 0 2
create_box 1 box
create_atoms 1 box
mass 1 40.0
velocity all create 600.0 9999
pair_style lj/cut 5.0
pair_coeff 1 1 0.01032 3.405
timestep 2e-3
fix s all msst z 28.0 q 200 mu 3e2
run 2
"""


def test_msst_refused_on_cuda(tmp_path):
    p = tmp_path / "in.msst"
    p.write_text(TINY)
    with pytest.raises(NotSupportedError) as err:
        mdgpu.Simulation.from_lammps(str(p), backend="cuda")
    msg = str(err.value)
    assert "\n" not in msg
    assert msg.endswith("run: fix msst is not supported on the cuda backend yet "
                   "(its per-atom velocity update has no device primitive)")
