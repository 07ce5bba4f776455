"""cuda backend under the CUDA simulator: a minimisation with fix indent's energy in the
minimised energy (fix_modify energy yes) and enforce2d ends where the cpu backend's does
after the same iterations. Tiny: 32 atoms, 10 iterations."""
import os

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402

SLAB = """
dimension 2
boundary p s p
lattice hex 0.9
region box block 0 4 0 4 -0.25 0.25
create_box 1 box
create_atoms 1 box
mass 1 1.0
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
region low block INF INF INF 1.25 INF INF
group lower region low
fix 2 lower setforce 0.0 0.0 0.0
fix 5 all enforce2d
fix 4 all indent 500.0 sphere 2 4.2 0 2.0
fix_modify 4 energy yes
thermo_style custom step pe f_4 f_4[2]
thermo 2
minimize 0.0 0.0 10 100
"""


def test_cuda_indent_minimize_equals_cpu(tmp_path):
    path = tmp_path / "in.min"
    path.write_text(SLAB)
    cpu, gpu = (mdgpu.Simulation.from_lammps(str(path), backend=b) for b in ("cpu", "cuda"))
    assert gpu.step == cpu.step == 10
    assert cpu.thermo["f_4"][0] > 0.0  # the indenter touches the slab
    assert cpu.thermo["PotEng"][-1] < cpu.thermo["PotEng"][0] - 1e-3  # and the line search moves
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-10)
    print("cuda indent minimize matches cpu")
