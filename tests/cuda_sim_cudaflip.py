"""cuda backend under the CUDA simulator against the cpu backend for LAMMPS's box flip of fix
deform (collected by test_cuda_simulator.py with NUMBA_ENABLE_CUDASIM=1): an xy erate shear,
and a yz one whose flip moves xz by xy, that pass half a box length and flip (the device
kernel changes the image flags and remaps the atoms; the flip's forced build reaches the
device through the control block when the device decides the rebuilds, through the host's
schedule with check no); and fix npt's flip of xy past 0.6 lx, decided on the device at its
builds (box_flip.nh_flip). Tiny: 32 atoms, <= 25 steps a case; the tolerances of
cuda_sim_cudatri.py."""
import os

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402

# 32 atoms in a 2x2x2 fcc prism (2 lattice units, 3.36, a side) tilted close to the flip threshold
PRISM = """
units lj
lattice fcc 0.8442
region box prism 0 2 0 2 0 2 {tilt}
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.5 87287 loop geom
pair_style lj/cut 1.5
pair_coeff 1 1 1.0 1.0 1.5
"""

NPT = """
fix 1 all npt temp 1.5 1.5 0.1 x 1.0 1.0 0.5 y 1.0 1.0 0.5 z 1.0 1.0 0.5 xy -3.0 -3.0 0.1
thermo_style custom step temp pe etotal press pxy xy xz yz econserve
thermo 4
"""

CASES = {
    # xy passes 0.5 lx near step 8 and flips at the next step; the device decides the builds
    "xy_check": PRISM.format(tilt="0.95 0 0") + """
neigh_modify delay 0 every 1 check yes
fix 1 all nve
fix 2 all deform 1 xy erate 0.5 units box
thermo_style custom step temp pe etotal press pxy xy
thermo 4
run 16
""",
    # yz flips, which moves xz by the (fixed) xy; builds scheduled on the host every 5 steps
    # (check no), so the flip's forced build comes off that schedule; remap v + nvt/sllod
    "yz_every": PRISM.format(tilt="0.6 0 -0.95") + """
neigh_modify delay 0 every 5 check no
velocity all set NULL -2.0 NULL sum yes
fix 1 all nvt/sllod temp 1.5 1.5 0.2
fix 2 all deform 1 yz erate -0.8 remap v units box
thermo_style custom step temp pe etotal press pxy pyz xy xz yz
thermo 6
run 24
""",
    # the barostat drives xy past 0.6 lx (near step 8): the device decides the flip at the
    # build it decided (the tilt lives there between host syncs)
    "npt_check": PRISM.format(tilt="1.15 0 0") + NPT + """
neigh_modify delay 0 every 1 check yes
run 12
""",
    # the same flip at a build the host scheduled (every 2, check no; the second run)
    "npt_every": PRISM.format(tilt="1.15 0 0") + NPT + """
run 5
neigh_modify delay 0 every 2 check no
run 7
""",
}


def _run(text, backend, tmp_path):
    path = tmp_path / f"in.{backend}"
    path.write_text(text)
    return mdgpu.Simulation.from_lammps(str(path), backend=backend)


@pytest.mark.parametrize("name", sorted(CASES))
def test_cuda_flip_equals_cpu(tmp_path, name):
    cpu, gpu = (_run(CASES[name], b, tmp_path) for b in ("cpu", "cuda"))
    assert set(gpu.thermo) == set(cpu.thermo)
    for key in cpu.thermo:
        np.testing.assert_allclose(gpu.thermo[key], cpu.thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)
    np.testing.assert_allclose(gpu.velocities, cpu.velocities, rtol=0, atol=1e-10)
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-10)
    np.testing.assert_array_equal(gpu.state.image[np.argsort(gpu.state.ids)],
                                  cpu.state.image[np.argsort(cpu.state.ids)])
    for t in ("xy", "xz", "yz"):
        np.testing.assert_allclose(getattr(gpu.box, t), getattr(cpu.box, t), rtol=0, atol=1e-12, err_msg=t)
    # the flip happened: a tilt jumped by one box length (its sign changed) within the run
    col = {k.lower(): k for k in cpu.thermo}
    if name != "yz_every":
        assert cpu.thermo[col["xy"]][0] > 0.0 > cpu.thermo[col["xy"]][-1]
    else:
        assert cpu.thermo[col["yz"]][0] < 0.0 < cpu.thermo[col["yz"]][-1]
        assert cpu.thermo[col["xz"]][0] == 0.0 and cpu.box.xz == cpu.box.xy  # xz moved by xy
