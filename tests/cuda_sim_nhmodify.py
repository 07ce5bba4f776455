"""cuda backend under the CUDA simulator against the cpu backend (collected by
test_cuda_simulator.py with NUMBA_ENABLE_CUDASIM=1) for fix nph / npt with fix deform on a
tilted prism (the deform's tilt goes into the barostat's device box, no host sync between the
thermo rows) and for fix_modify temp / press of fix npt with a biased temperature compute (the
bias removed and restored around the thermostat's scaling on the device). 32 atoms, <= 10
steps a case; tolerances as cuda_sim_cudatri.py."""
import os

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402

PRISM = """
units lj
lattice fcc 0.8442
region box prism 0 2 0 2 0 2 0.3 0 0
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.5 87287 loop geom
pair_style lj/cut 1.5
pair_coeff 1 1 1.0 1.0 1.5
neigh_modify delay 0 every 1 check yes
thermo_style custom step temp pe etotal press pxx pxy lx ly lz xy ecouple
thermo 5
"""

CASES = {
    "nph_deform": PRISM + """
fix 1 all nph aniso 1.0 1.0 0.5
fix 2 all deform 1 xy erate 0.2
run 10
""",
    "npt_temp_com": PRISM + """
velocity all set 0.5 NULL NULL sum yes
compute c1 all temp/com
compute p1 all pressure c1
fix 1 all npt temp 1.5 1.5 0.5 iso 1.0 1.0 0.5
fix_modify 1 temp c1 press p1
thermo_style custom step temp c_c1 pe press lx xy ecouple
run 10
""",
}


def _run(text, backend, tmp_path):
    path = tmp_path / f"in.{backend}"
    path.write_text(text)
    return mdgpu.Simulation.from_lammps(str(path), backend=backend)


@pytest.mark.parametrize("name", sorted(CASES))
def test_cuda_equals_cpu(tmp_path, name):
    cpu, gpu = (_run(CASES[name], b, tmp_path) for b in ("cpu", "cuda"))
    assert set(gpu.thermo) == set(cpu.thermo)
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    np.testing.assert_allclose(gpu.velocities, cpu.velocities, rtol=0, atol=1e-10)
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-10)
    xy = cpu.thermo[{k.lower(): k for k in cpu.thermo}["xy"]]
    lx = cpu.thermo[{k.lower(): k for k in cpu.thermo}["lx"]]
    assert lx[-1] != lx[0]  # the barostat changed the box
    if name == "nph_deform":
        assert xy[-1] != xy[0]  # and the deform its tilt
