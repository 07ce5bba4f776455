"""cuda backend under the CUDA simulator against the cpu backend for the box-changing dynamics
of a tilted box (collected by test_cuda_simulator.py with NUMBA_ENABLE_CUDASIM=1): fix deform
of a prism (tilt and length styles, remap x and v), fix nvt/sllod with its temp/deform, npt
with tri / xy xz yz couplings, fix momentum angular in a tilted box; and an npt box that
shrinks below its cell grid between two host syncs (the stencil widens on the device). Tiny systems: 32 atoms, <= 10 steps a case; the tolerances of the
other simulator cases (cuda_sim_deform.py, cuda_sim_triclinic.py)."""
import os

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402

# 32 atoms in a 2x2x2 fcc prism; a short cutoff keeps the simulator's work small
PRISM = """
units lj
lattice fcc 0.8442
region box prism 0 2 0 2 0 2 0.3 -0.2 0.1
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.5 87287 loop geom
pair_style lj/cut 1.5
pair_coeff 1 1 1.0 1.0 1.5
neigh_modify delay 0 every 1 check yes
thermo_style custom step temp pe etotal press pxx pxy pyz lx ly lz xy xz yz
thermo 5
"""

CASES = {
    # tilts by erate, vel and final, a length by trate (remap x); fix momentum's rotation
    # removal through the tilted images
    "deform_tilt": PRISM + """
velocity all set NULL -4.0 NULL sum yes
fix 1 all nve
fix 2 all deform 1 xy erate 0.05 xz vel 0.04 yz final 0.6 x trate 0.01 units box
fix 3 all momentum 2 angular
run 6
""",
    # remap v: crossings take the streaming velocity; nvt/sllod thermostats the thermal part
    # (a drift along -y makes the atoms on the y = lo face cross it at the first build)
    "sllod": PRISM + """
velocity all set NULL -4.0 NULL sum yes
fix 1 all nvt/sllod temp 1.5 1.5 0.2
fix 2 all deform 1 xy erate 0.5 yz erate -0.3 remap v
thermo_style custom step temp c_1_temp pe etotal press pxy lx xy yz
run 6
""",
    # the barostat's six box degrees of freedom, then xy xz yz alone with an iso-like z
    "npt_tri": PRISM + """
fix 1 all npt temp 1.5 1.5 0.1 tri 1.0 2.0 0.5 flip no
run 5
unfix 1
fix 1 all nph x 1.0 1.0 0.5 xy 0.0 0.2 0.5 xz 0.1 0.1 0.5 yz 0.0 0.0 0.5 flip no
run 5
""",
    # flip no past one box length: the lamda cells (2 along x) stop reaching the cutoff and
    # the device makes a new grid at the next build
    "deform_regrid": """
units lj
lattice fcc 0.2
region box prism 0 2 0 2 0 2 0 0 0
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.0 87287 loop geom
pair_style lj/cut 1.5
pair_coeff 1 1 1.0 1.0 1.5
neigh_modify delay 0 every 1 check yes
fix 1 all nve
fix 2 all deform 1 xy final 8.0 flip no units box
thermo_style custom step temp pe press pxy xy
thermo 6
run 6
""",
    # a dilute gas compressed by 45% in a length with no host sync in between: its 2 cells a
    # side fall below the list cutoff, and the device widens the stencil at each build
    "npt_shrink": """
units lj
lattice fcc 0.15
region box block 0 2 0 2 0 2
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 2.0 4928 loop geom
pair_style lj/cut 2.0
pair_coeff 1 1 1.0 1.0 2.0
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
fix 1 all npt temp 2.0 2.0 0.1 iso 5.0 5.0 0.05
thermo_style custom step temp pe press vol lx xy ecouple econserve
thermo 10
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
    if name == "deform_regrid":
        # the lamda cells narrowed below the cutoff's reach: the device re-grids at the next
        # build (regrid.py), no host re-grid and no extra rebuild
        assert gpu.backend.regrids == 0 and gpu.backend.grid_changes >= 1
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-10)
    np.testing.assert_array_equal(gpu.state.image[np.argsort(gpu.state.ids)],
                                  cpu.state.image[np.argsort(cpu.state.ids)])
    if name == "npt_shrink":
        # the set-up grid's 2 cells a side are narrower than the 2.3 list cutoff by the only
        # later sync (step 10): the builds in between had to widen the stencil
        assert (cpu.box.lengths / 2 < 2.3).all()
        return
    xy = cpu.thermo[{k.lower(): k for k in cpu.thermo}["xy"]]
    assert xy[-1] != xy[0]  # the box's shape changed
    if name in ("sllod", "deform_tilt"):
        assert (cpu.state.image[:, 1] != 0).any()  # atoms crossed the tilted y faces
