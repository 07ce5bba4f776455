"""cuda backend under the CUDA simulator: minimize ends at the cpu backend's energy after the
same iterations (run by test_minimize.py in a subprocess with NUMBA_ENABLE_CUDASIM=1). Tiny:
31 atoms, at most 20 iterations."""
import os

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402

CRYSTAL = """
units lj
lattice fcc 0.8442
region box block 0 2 0 2 0 2
create_box 1 box
create_atoms 1 box
mass 1 1.0
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
group gone id 5
delete_atoms group gone
displace_atoms all random 0.1 0.1 0.1 2024
group bottom id <= 4
fix hold bottom setforce 0.0 0.0 NULL
thermo 4
min_style STYLE
minimize 1e-12 1e-8 20 200
"""


@pytest.mark.parametrize("style", ["cg", "fire"])
def test_cuda_minimize_equals_cpu(tmp_path, style):
    path = tmp_path / "in.min"
    path.write_text(CRYSTAL.replace("STYLE", style))
    cpu, gpu = (mdgpu.Simulation.from_lammps(str(path), backend=b) for b in ("cpu", "cuda"))
    assert gpu.step == cpu.step > 5
    assert set(gpu.thermo) == set(cpu.thermo)
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-10)
    print("cuda minimize matches cpu")
