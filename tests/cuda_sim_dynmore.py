"""cuda backend under the CUDA simulator with fix indent (a moving sphere and a plane), fix
wall/region (block and sphere) and fix
press/berendsen (iso, and aniso with dilate partial), against the cpu backend (run by
test_cuda_simulator.py with NUMBA_ENABLE_CUDASIM=1). Tiny systems: the simulator runs each
thread as Python."""
import os

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402

BASE = """
units lj
boundary p p {zb}
lattice fcc 0.8442
region box block 0 2 0 2 0 3
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.2 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
neigh_modify delay 0 every 1 check yes
region low block INF INF INF INF INF 1.5
group low region low
fix 1 all nve
{fixes}
thermo_style custom step temp pe etotal press vol {extra}
thermo 5
run 15
"""

INDENT = BASE.format(zb="s", extra="f_2 f_2[1] f_2[3] f_3 f_3[3]", fixes="""
variable zc equal "5.5 - 2.0*step*dt"
fix 2 all indent 30.0 sphere 1.0 1.0 v_zc 1.5 units box
fix 3 all indent 10.0 plane z 0.2 lo
fix_modify 2 energy yes""")
WALL_REGION = BASE.format(zb="s", extra="f_2 f_2[3] f_3", fixes="""
region cage block -1.0 5.0 -1.0 5.0 -0.8 5.84 units box
region ball sphere 1.26 1.26 2.5 4.0 units box
fix 2 all wall/region cage lj93 1.0 0.5 1.2
fix 3 all wall/region ball harmonic 5.0 1.0 1.0""")
PRESS_ISO = BASE.format(zb="p", extra="lx", fixes="fix 2 all press/berendsen iso 3.0 3.0 0.2")
PRESS_ANISO = BASE.format(zb="p", extra="lx lz pxx", fixes="fix 2 low press/berendsen aniso 0.5 0.5 0.2 "
                          "couple xy modulus 5.0 dilate partial")


@pytest.mark.parametrize("text", [INDENT, WALL_REGION, PRESS_ISO, PRESS_ANISO],
                         ids=["indent", "wall-region", "press-iso", "press-aniso"])
def test_cuda_equals_cpu(tmp_path, text):
    path = tmp_path / "in.case"
    path.write_text(text)
    cpu, gpu = [mdgpu.Simulation.from_lammps(str(path), backend=b) for b in ("cpu", "cuda")]
    assert set(gpu.thermo) == set(cpu.thermo)
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-10)
