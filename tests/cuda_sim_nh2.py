"""cuda backend under the CUDA simulator against the cpu backend (collected by
test_cuda_simulator.py with NUMBA_ENABLE_CUDASIM=1) for fix npt (and press/berendsen) on x and y with fix
deform on z of an orthogonal box, and compute temp/deform as a thermostat's temperature under
a barostat on a tilted box: thermo every 5 steps, so between the host syncs the device box is the
barostat's, and deform's change must reach the device without the lagging host lengths.
32 atoms, 10 steps a case; tolerances as cuda_sim_nhmodify.py."""
import os

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402

BLOCK = """
units lj
lattice fcc 0.8442
region box block 0 2 0 2 0 2
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.5 87287 loop geom
pair_style lj/cut 1.5
pair_coeff 1 1 1.0 1.0 1.5
neigh_modify delay 0 every 1 check yes
thermo_style custom step temp pe etotal press pxx lx ly lz ecouple
thermo 5
"""

PRISM = BLOCK.replace("region box block 0 2 0 2 0 2", "region box prism 0 2 0 2 0 2 0.3 0 0") + """
thermo_style custom step temp pe etotal press pxx lx ly lz xy ecouple
"""

CASES = {
    "npt_xy_deform_z": BLOCK + """
fix 1 all npt temp 1.5 1.5 0.5 x 1.0 1.0 0.2 y 1.0 1.0 0.2
fix 2 all deform 1 z erate 0.5
run 10
""",
    "press_berendsen_xy_deform_z": BLOCK + """
fix 0 all nve
fix 1 all press/berendsen x 1.0 1.0 0.2 y 1.0 1.0 0.2
fix 2 all deform 1 z erate 0.5
run 10
""",
    # compute temp/deform's streaming velocity under a barostat that changes ly between the
    # host syncs: a thermostat (and the barostat) reduce it on the device
    "nph_iso_deform_xy_tempdeform": PRISM + """
compute td all temp/deform
fix 1 all nph iso 1.0 1.0 0.5
fix 2 all deform 1 xy erate 0.5 remap v
fix 3 all temp/berendsen 1.5 1.5 0.1
fix_modify 3 temp td
thermo_modify temp td
run 10
""",
    "npt_iso_deform_xy_tempdeform": PRISM + """
compute td all temp/deform
fix 1 all npt temp 1.5 1.5 0.5 iso 1.0 1.0 0.5
fix 2 all deform 1 xy erate 0.5 remap v
fix_modify 1 temp td
thermo_modify temp td
run 10
""",
    "npt_xy_deform_z_thermo_tempdeform": BLOCK + """
compute td all temp/deform
fix 1 all npt temp 1.5 1.5 0.5 x 1.0 1.0 0.2 y 1.0 1.0 0.2
fix 2 all deform 1 z erate 0.5 remap v
thermo_modify temp td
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
    keys = {k.lower(): k for k in cpu.thermo}
    for dim in ("lx", "lz"):  # the barostat changed x, the deform z
        col = cpu.thermo[keys[dim]]
        assert col[-1] != col[0]
