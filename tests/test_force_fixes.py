"""fix setforce, addforce and aveforce against LAMMPS (the lammps module, same process): the
printed thermo rows of a 3-D LJ liquid with a frozen bottom layer, a driven top layer and an
averaged slab, and of a 2-D sheet; the refusals as one-line errors; and the cuda backend under
the CUDA simulator against cpu (cuda_sim_force_fixes.py, run by test_cuda_simulator.py)."""
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import lammps_by_id, lammps_run, mdgpu_run, script_error, write
from test_lammps_agreement import _thermo_rows

HERE = os.path.dirname(os.path.abspath(__file__))

# 500-atom fcc liquid; layers by region: bottom (z < 1 lattice), top (z > 4), slab (2 < z < 3).
LIQUID = """
units lj
lattice fcc 0.8442
region box block 0 5 0 5 0 5
create_box 1 box
create_atoms 1 box
mass 1 1.0
region bottom block INF INF INF INF INF 0.9
region top block INF INF INF INF 4.0 INF
region slab block INF INF INF INF 2.0 2.9
group bottom region bottom
group top region top
group slab region slab
group mobile subtract all bottom
velocity all create 1.4 87287 loop geom
velocity bottom set 0.0 0.0 0.0
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve
{fixes}
thermo_style custom step temp pe ke etotal press pxx pzz
thermo_modify norm no
thermo 10
run 100
"""

# 2-D sheet, 144 atoms (z straddles 0, as LAMMPS wants in 2-D).
SHEET = """
units lj
dimension 2
lattice hex 0.7
region box block 0 6 0 6 -0.1 0.1
create_box 1 box
create_atoms 1 box
mass 1 1.0
region low block INF INF INF 1.0 INF INF
group low region low
velocity all create 1.0 4711 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve
fix 2 all enforce2d
{fixes}
thermo_style custom step temp pe etotal press
thermo 10
run 100
"""


def _rows_both(tmp_path, text):
    lmp_log = str(tmp_path / "log.lammps")
    lammps_run(text, log=lmp_log).close()
    ours = tmp_path / "log.mdgpu"
    mdgpu_run(tmp_path, text, log=str(ours)).close()
    return _thermo_rows(open(lmp_log).read()), _thermo_rows(ours.read_text())


CASES_3D = {
    "frozen-bottom": "fix 2 bottom setforce 0.0 0.0 0.0",
    "setforce-null": "fix 2 bottom setforce NULL 0.0 NULL",
    "setforce-nonzero": "fix 2 bottom setforce 0.0 0.0 0.3",
    "driven-top": "fix 2 bottom setforce 0.0 0.0 0.0\nfix 3 top addforce 0.5 0.0 -0.1",
    "addforce-every": "fix 3 top addforce 0.0 0.8 0.0 every 3",
    # the slab starts at rest, so with one force for all its atoms it moves as a rigid plate
    "aveforce-slab": "velocity slab set 0.0 0.0 0.0\nfix 2 bottom setforce 0.0 0.0 0.0\n"
                     "fix 3 slab aveforce 0.0 0.0 0.0",
    "aveforce-push": "velocity slab set 0.0 0.0 0.0\nfix 3 slab aveforce NULL NULL -0.05",
    # NULL x and z: those components keep each atom's own force
    "aveforce-null": "fix 3 slab aveforce NULL 0.0 NULL",
}


@pytest.mark.parametrize("fixes", list(CASES_3D.values()), ids=list(CASES_3D))
def test_3d_liquid_rows_equal_lammps(tmp_path, fixes):
    ref, ours = _rows_both(tmp_path, LIQUID.format(fixes=fixes))
    assert len(ref) == 12
    assert ours == ref


A = (4 / 0.8442) ** (1 / 3)  # fcc lattice constant of LIQUID (sigma)


def _start_positions(text):
    return lammps_by_id(lammps_run(text.replace("run 100", "run 0")), "x")


def test_frozen_layer_does_not_move_and_positions_follow_lammps(tmp_path):
    """setforce 0 0 0 on atoms at rest: they stay exactly where they started, in both engines;
    the others follow LAMMPS's trajectory."""
    text = LIQUID.format(fixes="fix 2 bottom setforce 0.0 0.0 0.0\nfix 3 top addforce 0.5 0.0 0.0")
    lmp = lammps_run(text)
    sim = mdgpu_run(tmp_path, text)
    x0 = _start_positions(text)
    bottom = x0[:, 2] < 0.9 * A
    assert bottom.sum() == 100  # two (001) layers of 50
    np.testing.assert_array_equal(sim.positions[bottom], x0[bottom])
    assert (sim.velocities[bottom] == 0.0).all()
    assert np.abs(sim.positions[~bottom] - x0[~bottom]).max() > 0.1
    np.testing.assert_allclose(sim.positions, lammps_by_id(lmp, "x"), rtol=0, atol=1e-8)
    np.testing.assert_allclose(sim.velocities, lammps_by_id(lmp, "v"), rtol=0, atol=1e-8)


def test_aveforce_gives_every_group_atom_the_same_force(tmp_path):
    """After aveforce 0.1 NULL -0.2, the slab's atoms share one x and one z force (the group
    average plus the value) while y stays each atom's own; the forces are LAMMPS's."""
    text = LIQUID.format(fixes="fix 3 slab aveforce 0.1 NULL -0.2").replace("run 100", "run 7")
    lmp = lammps_run(text)
    sim = mdgpu_run(tmp_path, text)
    x0 = _start_positions(LIQUID.format(fixes=""))
    slab = (x0[:, 2] > 2.0 * A - 1e-9) & (x0[:, 2] < 2.9 * A)
    assert slab.sum() == 100
    f = sim.forces
    assert len(np.unique(f[slab, 0])) == 1 and len(np.unique(f[slab, 2])) == 1
    assert len(np.unique(f[slab, 1])) > 50
    np.testing.assert_allclose(f, lammps_by_id(lmp, "f"), rtol=0, atol=1e-7)
    np.testing.assert_allclose(sim.positions, lammps_by_id(lmp, "x"), rtol=0, atol=1e-9)


@pytest.mark.parametrize("fixes", ["fix 3 low setforce 0.0 0.0 NULL",
                                   "fix 3 low addforce 0.3 0.2 0.0 every 2",
                                   "fix 3 low aveforce NULL 0.0 NULL"],
                         ids=["setforce", "addforce-every", "aveforce"])
def test_2d_sheet_rows_equal_lammps(tmp_path, fixes):
    ref, ours = _rows_both(tmp_path, SHEET.format(fixes=fixes))
    assert len(ref) == 12
    assert ours == ref


REFUSALS = [
    ("fix 2 all setforce v_fx 0.0 0.0", "fix setforce with a variable force (v_fx) is not supported by mdgpu"),
    ("fix 2 all setforce 0.0 0.0 0.0 region r", "fix setforce keyword region is not supported by mdgpu"),
    ("fix 2 all setforce 0.0 0.0", "missing arguments (usage: fix ID GROUP setforce fx fy fz [region ID])"),
    ("fix 2 all setforce 0.0 abc 0.0", "Expected floating point parameter instead of 'abc' in input script or data file"),
    ("fix 2 all setforce 0.0 0.0 0.0 every 2",
     "unknown keyword every (usage: fix ID GROUP setforce fx fy fz [region ID])"),
    ("fix 2 all addforce NULL 0.0 0.0", "fix addforce takes a number for fx, not NULL"),
    ("fix 2 all addforce 0.0 v_f 0.0", "fix addforce with a variable force (v_f) is not supported by mdgpu"),
    ("fix 2 all addforce 0.0 0.0 1.0 region r", "fix addforce keyword region is not supported by mdgpu"),
    ("fix 2 all addforce 0.0 0.0 1.0 energy v_e", "fix addforce keyword energy is not supported by mdgpu"),
    ("fix 2 all addforce 0.0 0.0 1.0 every 0", "fix addforce every must be a positive integer"),
    ("fix 2 all addforce 0.0 0.0 1.0 every", "missing value for keyword every"),
    ("fix 2 all aveforce NULL NULL v_z", "fix aveforce with a variable force (v_z) is not supported by mdgpu"),
    ("fix 2 all aveforce NULL NULL 0.0 region r", "fix aveforce keyword region is not supported by mdgpu"),
]


@pytest.mark.parametrize("line, message", REFUSALS, ids=[m for _, m in REFUSALS])
def test_refusals_are_one_line(tmp_cwd, line, message):
    text = LIQUID.format(fixes=line).replace("run 100", "")
    path = write(tmp_cwd, text)
    lineno = text.splitlines().index(line) + 1
    assert script_error(path) == f"{path}:{lineno}: fix: {message}"


def test_reference_backend_equals_cpu(tmp_path):
    """The reference backend (numpy primitives, the scalar program interpreted) against cpu."""
    text = LIQUID.format(fixes="fix 2 bottom setforce 0.0 NULL 0.0\nfix 3 top addforce 0.2 0.0 0.1 every 2\n"
                               "fix 4 slab aveforce NULL 0.0 0.05").replace("run 100", "run 20")
    text = text.replace("block 0 5 0 5 0 5", "block 0 3 0 3 0 5")
    runs = [mdgpu_run(tmp_path, text, backend=b) for b in ("reference", "cpu")]
    for key in ("Temp", "TotEng", "Press", "Pzz"):
        np.testing.assert_allclose(runs[0].thermo[key], runs[1].thermo[key], rtol=1e-10, atol=1e-12)


# Hot fcc gas between walls: x walls at the fixed box faces (EDGE), z walls inside the box in
# lattice spacings (the default units) or distance (units box); y periodic.
WALLS = """
units lj
boundary f p f
lattice fcc 0.5
region box block 0 4 0 4 0 5
create_box 1 box
region inner block INF INF INF INF 0.5 4.2
create_atoms 1 region inner
mass 1 1.0
velocity all create 3.0 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve
{fixes}
thermo_style custom step temp pe etotal press pxx pzz atoms
thermo 10
run 100
"""

WALL_CASES = {
    "edge-and-lattice": "fix 2 all wall/reflect xlo EDGE xhi EDGE zlo 0.4 zhi 4.3",
    "units-box": "fix 2 all wall/reflect zhi 8.0 zlo 1.0 xhi EDGE xlo EDGE units box",
}


@pytest.mark.parametrize("boundary", ["f p f", "m p m"])
@pytest.mark.parametrize("fixes", list(WALL_CASES.values()), ids=list(WALL_CASES))
def test_wall_reflect_rows_equal_lammps(tmp_path, fixes, boundary):
    """EDGE is the box face when the fix is defined, also where the box shrink-wraps (m)."""
    text = WALLS.format(fixes=fixes).replace("boundary f p f", f"boundary {boundary}")
    ref, ours = _rows_both(tmp_path, text)
    assert len(ref) == 12
    assert ours == ref


def test_wall_reflect_keeps_atoms_that_lammps_loses_without_it(tmp_path):
    """Without the walls LAMMPS loses atoms through the fixed x faces in these 100 steps, so
    the walls above really reflect; with them every atom stays inside, at LAMMPS's positions."""
    bare = lammps_run(WALLS.format(fixes="").replace("thermo 10", "thermo 10\nthermo_modify lost ignore"))
    n0 = lammps_run(WALLS.format(fixes="").replace("run 100", "run 0")).get_natoms()
    assert bare.get_natoms() < n0
    text = WALLS.format(fixes=WALL_CASES["edge-and-lattice"])
    lmp = lammps_run(text)
    sim = mdgpu_run(tmp_path, text)
    assert sim.state.natoms == n0
    a = (4 / 0.5) ** (1 / 3)
    assert sim.positions[:, 0].min() >= 0.0 and sim.positions[:, 0].max() <= 4 * a
    assert sim.positions[:, 2].min() >= 0.4 * a and sim.positions[:, 2].max() <= 4.3 * a
    np.testing.assert_allclose(sim.positions, lammps_by_id(lmp, "x"), rtol=0, atol=1e-8)


def test_wall_reflect_2d_rows_equal_lammps(tmp_path):
    text = SHEET.format(fixes="fix 3 all wall/reflect xlo EDGE xhi EDGE ylo EDGE yhi EDGE").replace(
        "units lj\n", "units lj\nboundary f f p\n").replace("velocity all create 1.0", "velocity all create 3.0")
    ref, ours = _rows_both(tmp_path, text)
    assert len(ref) == 12
    assert ours == ref


WALL_REFUSALS = [
    ("fix 2 all wall/reflect ylo EDGE", "Cannot use fix wall/reflect in periodic dimension y"),
    ("fix 2 all wall/reflect xlo EDGE xlo 1.0", "Wall defined twice in fix wall/reflect command"),
    ("fix 2 all wall/reflect xlo v_w", "fix wall/reflect with a variable wall (v_w) is not supported by mdgpu"),
    ("fix 2 all wall/reflect units box",
     "fix wall/reflect needs at least one wall (usage: fix ID GROUP wall/reflect face EDGE|coord ... "
     "[units lattice|box])"),
    ("fix 2 all wall/reflect xlo EDGE units metal",
     "expected lattice or box for units (usage: fix ID GROUP wall/reflect face EDGE|coord ... [units lattice|box])"),
]


@pytest.mark.parametrize("line, message", WALL_REFUSALS, ids=[m[:40] for _, m in WALL_REFUSALS])
def test_wall_reflect_refusals(tmp_cwd, line, message):
    text = WALLS.format(fixes=line).replace("run 100", "")
    path = write(tmp_cwd, text)
    lineno = text.splitlines().index(line) + 1
    assert script_error(path) == f"{path}:{lineno}: fix: {message}"


def test_wall_reflect_z_refused_in_2d(tmp_cwd):
    """In 2-D z is periodic: a z wall is refused as LAMMPS refuses it (periodic dimension z)."""
    text = SHEET.format(fixes="fix 3 all wall/reflect zlo EDGE").replace("run 100", "")
    path = write(tmp_cwd, text)
    assert script_error(path).endswith("fix: Cannot use fix wall/reflect in periodic dimension z")


def test_reference_backend_walls_equal_cpu(tmp_path):
    text = WALLS.format(fixes=WALL_CASES["edge-and-lattice"]).replace("run 100", "run 30")
    runs = [mdgpu_run(tmp_path, text, backend=b) for b in ("reference", "cpu")]
    for key in ("Temp", "TotEng", "Press", "Pxx"):
        np.testing.assert_allclose(runs[0].thermo[key], runs[1].thermo[key], rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(runs[0].positions, runs[1].positions, rtol=0, atol=1e-10)


