"""cuda backend under the CUDA simulator against the cpu backend (run by test_cuda_simulator.py
with NUMBA_ENABLE_CUDASIM=1): fix wall/region with a prism and a cylinder (side in), a block, a
cylinder, a prism and a plane (side out) and the morse style; fix indent cone and a sphere indenter in
a triclinic box. 32 atoms, 10 steps: the simulator runs each thread as Python."""
import os

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402

BASE = """
units lj
lattice fcc 0.8442
{box}
create_box 1 box
region lat block 0 1.9 0 1.9 0 1.9
create_atoms 1 region lat
mass 1 1.0
velocity all create 1.2 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
fix 1 all nve
{fixes}
thermo_style custom step temp pe etotal press {extra}
thermo 2
run 10
"""

WALLS = BASE.format(box="region box block -1 3 -1 3 -1 3", extra="f_2 f_2[1] f_3 f_3[2] f_4 f_4[3] f_5 f_6 f_7",
                    fixes="""
region tilted prism -0.3 1.8 -0.3 1.8 -0.3 1.8 0.1 0.05 -0.1
region rod cylinder z 0.25 0.25 0.1 0.2 1.3
region cube block 0.65 0.85 0.65 0.85 0.65 0.85 side out
region can cylinder z 0.75 0.75 1.3 -0.3 1.8
region wedge prism 1.15 1.3 1.15 1.3 0.15 0.3 0.05 0.0 0.04 side out
region rodout cylinder z 0.25 0.25 0.1 0.2 1.3 side out
fix 2 all wall/region tilted morse 1.0 1.5 0.5 1.2
fix 3 all wall/region rodout harmonic 5.0 1.0 0.8
fix 4 all wall/region cube lj93 0.2 0.5 1.0
fix 5 all wall/region can lj126 0.5 0.5 1.0
fix 6 all wall/region wedge lj1043 0.1 0.5 1.0
region lid plane 0 0 1.8 0 0.05 1 side out
fix 7 all wall/region lid lj93 0.5 0.5 1.0
fix_modify 2 energy yes""")
INDENT = BASE.format(box="region box prism 0 2 0 2 0 2 0.4 0.3 -0.2", extra="f_2 f_2[1] f_2[3] f_3 f_3[2]", fixes="""
variable zl equal "0.9 - 2.0*step*dt"
fix 2 all indent 30.0 cone z 1.7 1.8 0.3 0.8 v_zl 2.6 units lattice
fix 3 all indent 20.0 sphere 1.9 0.1 1.0 0.8 units lattice
fix_modify 2 energy yes""")


@pytest.mark.parametrize("text", [WALLS, INDENT], ids=["wall-region-shapes", "indent-cone-triclinic"])
def test_cuda_equals_cpu(tmp_path, text):
    path = tmp_path / "in.case"
    path.write_text(text)
    cpu, gpu = [mdgpu.Simulation.from_lammps(str(path), backend=b) for b in ("cpu", "cuda")]
    assert set(gpu.thermo) == set(cpu.thermo)
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-10)
    # not vacuous: every wall and indenter touches atoms
    for key in cpu.thermo:
        if key.startswith("f_") and "[" not in key:
            assert np.any(np.abs(cpu.thermo[key]) > 1e-8), key
