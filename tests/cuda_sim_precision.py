"""cuda backend under the CUDA simulator: the offset test of tests/test_precision_offset.py
on a tiny system (32 atoms, 10 steps; run by test_cuda_simulator.py with
NUMBA_ENABLE_CUDASIM=1, as every tests/cuda_sim_*.py file). fix momentum with ``angular`` runs every 5 steps, so the group sums
of positions (m x, angular momentum and inertia about the centre of mass) and the rotation
removal go through the single-precision origin shifts (backends/cuda/origin.py): a centre
left in the wrong frame would remove a huge false rotation and change TotEng at once."""
import os
import sys

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from test_precision_offset import check_offsets, run_offset  # noqa: E402

MOMENTUM = "fix 2 all momentum 5 linear 1 1 1 angular"


@pytest.mark.parametrize("precision,offsets", [("single", (0.0, 1.0e7)), ("mixed", (0.0, 1.0e7))])
def test_cuda_offsets(tmp_path, precision, offsets):
    rows = check_offsets(tmp_path, 2, "cuda", precision, offsets=offsets, nsteps=10, extra=MOMENTUM)
    print(precision, rows)


# Every other primitive that crosses the device frame in absolute coordinates: wall planes
# (wall/reflect at EDGE, wall/lj93 at a coordinate) and the shrink-wrapped bounds of a
# non-periodic z, spring/self's per-atom anchors, and the barostat's dilation about its
# fixed point with the new bounds written back.
WALLS = ("change_box all boundary p p m\n" + MOMENTUM +
         "\nfix 3 all wall/reflect zlo EDGE zhi EDGE\nfix 4 all spring/self 5.0\n"
         "fix 5 all wall/lj93 zlo {zlo} 1.0 1.0 2.5")
NPT = "unfix 1\nfix 1 all npt temp 1.4 1.4 0.1 iso 1.0 1.0 0.5"


@pytest.mark.parametrize("extra", [WALLS, NPT], ids=["momentum-walls-spring", "npt"])
def test_cuda_single_at_offset_equals_cpu(tmp_path, extra):
    """The device frame is invisible from the host: positions and box read back at 1e6 and
    the thermo rows agree with the cpu backend's single run (both relative float32)."""
    off = 1.0e6
    extra = extra.format(zlo=repr(off - 0.5))
    gpu = run_offset(tmp_path, 2, off, "cuda", "single", nsteps=10, extra=extra)
    cpu = run_offset(tmp_path, 2, off, "cpu", "single", nsteps=10, extra=extra)
    np.testing.assert_allclose(gpu.state.box.lo, cpu.state.box.lo, rtol=0, atol=1e-4)
    np.testing.assert_allclose(gpu.state.box.hi, cpu.state.box.hi, rtol=0, atol=1e-4)
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-4)
    for key in ("TotEng", "PotEng", "Temp"):
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-5, err_msg=key)
