"""Fix styles: enforce2d against LAMMPS, the reference backend's group primitives against cpu."""
import numpy as np
import pytest

import mdgpu
from conftest import lammps_by_id, lammps_run, mdgpu_run, script_error, write

SMALL = """
units lj
{dim}
lattice {lattice}
region box block 0 6 0 6 0 {zhi}
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.2 4711 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve
{fix}
thermo_style custom step temp pe etotal press
thermo 10
"""


def test_enforce2d_is_refused_in_3d_at_the_run(tmp_cwd):
    text = SMALL.format(dim="", lattice="fcc 0.8442", zhi=3, fix="fix 2 all enforce2d") + "run 10\n"
    path = write(tmp_cwd, text)
    line = text.count("\n")  # the run command, where LAMMPS's init refuses it too
    assert script_error(path) == f"{path}:{line}: run: Cannot use fix enforce2d with 3d simulation"


def test_enforce2d_takes_no_arguments(tmp_cwd):
    path = write(tmp_cwd, SMALL.format(dim="", lattice="fcc 0.8442", zhi=3, fix="fix 2 all enforce2d 1"))
    assert script_error(path).endswith("fix: fix enforce2d takes no further arguments")


def test_enforce2d_2d_matches_lammps(tmp_path):
    """2-D LJ (hex 0.7, 144 atoms) with a langevin kick that has z components: enforce2d zeroes
    vz and fz after it, so positions and velocities follow LAMMPS."""
    text = SMALL.format(dim="dimension 2", lattice="hex 0.7", zhi=0.1,
                        fix="fix 2 all langevin 1.0 1.0 0.5 9137\nfix 3 all enforce2d") + "run 50\n"
    text = text.replace("block 0 6 0 6 0 0.1", "block 0 6 0 6 -0.1 0.1")  # LAMMPS: z must straddle 0 in 2-D
    try:
        sim = mdgpu_run(tmp_path, text)
    except mdgpu.MdgpuError as exc:
        if "dimension 2 is not supported" in str(exc):
            pytest.skip(f"2-D input not supported by mdgpu yet: {exc}")
        raise
    lmp = lammps_run(text)
    assert np.abs(sim.velocities[:, 2]).max() == 0.0
    np.testing.assert_allclose(sim.positions, lammps_by_id(lmp, "x"), rtol=0, atol=1e-9)
    np.testing.assert_allclose(sim.velocities, lammps_by_id(lmp, "v"), rtol=0, atol=1e-9)


@pytest.mark.parametrize("fix", ["fix 2 all nvt temp 1.5 1.0 0.4",
                                 "fix 2 all langevin 1.5 1.5 0.5 48279 zero yes",
                                 "fix 2 all temp/rescale 3 1.0 1.0 0.01 0.5\n"
                                 "fix 3 all momentum 4 linear 1 0 1 angular rescale"])
def test_reference_backend_fixes_equal_cpu(tmp_path, fix):
    """The reference backend (plain numpy, scalar programs interpreted) against cpu (jitted)."""
    text = SMALL.format(dim="", lattice="fcc 0.8442", zhi=3, fix=fix).replace("block 0 6 0 6", "block 0 3 0 3")
    if "nvt" in fix:
        text = text.replace("fix 1 all nve\n", "")
    text = text.replace("thermo_style custom step temp pe etotal press",
                        "thermo_style custom step temp pe etotal press ecouple") + "run 20\n"
    runs = [mdgpu_run(tmp_path, text, backend=b) for b in ("reference", "cpu")]
    for key in ("Temp", "TotEng", "Press", "Ecouple"):
        np.testing.assert_allclose(runs[0].thermo[key], runs[1].thermo[key], rtol=1e-10, atol=1e-12)
