"""fix deform, fix nvt/sllod and compute temp/deform against LAMMPS (the lammps module, same
process): the printed rows of a 3-D LJ shear (prism box, xy erate with remap v, nvt/sllod,
temp/deform) and of an orthogonal box deformed with every length style under nve (box lengths
and thermo), the final box and positions by id; LAMMPS's refusals as one-line errors. The cuda
backend's cases are in cuda_sim_deform.py (run by test_cuda_simulator.py)."""
import os

import numpy as np
import pytest

import mdgpu
from conftest import INPUTS, lammps_by_id, lammps_run, write
from test_triclinic import thermo_rows


def _both(tmp_path, text, path=None):
    """(LAMMPS's rows, mdgpu's rows, LAMMPS instance, Simulation) of one script."""
    path = path or write(tmp_path, text)
    lmp = lammps_run(text, log=str(tmp_path / "log.lammps"))
    sim = mdgpu.Simulation.from_lammps(path, backend="cpu", log=str(tmp_path / "log.mdgpu"))
    sim.close()
    ref = thermo_rows(open(tmp_path / "log.lammps").read())
    ours = thermo_rows(open(tmp_path / "log.mdgpu").read())
    return ref, ours, lmp, sim


def test_shear_sllod_rows_match_lammps(tmp_path):
    path = os.path.join(INPUTS, "in.shear_sllod")
    ref, ours, lmp, sim = _both(tmp_path, open(path).read(), path)
    assert len(ref) == len(ours) == 101
    assert ours[:100] == ref[:100]
    # the run sheared the box (tilt grew) and atoms crossed y faces with the velocity remap
    assert float(ref[-1].split()[8]) > 2.0
    np.testing.assert_allclose(sim.velocities, lammps_by_id(lmp, "v"), rtol=0, atol=1e-8)
    lmp.close()


ORTHO = """
units           lj
atom_style      atomic
lattice         fcc 0.8442
region          box block 0 5 0 5 0 5
create_box      1 box
create_atoms    1 box
mass            1 1.0
velocity        all create 1.0 87287 loop geom
pair_style      lj/cut 2.5
pair_coeff      1 1 1.0 1.0 2.5
neighbor        0.3 bin
neigh_modify    every 1 delay 0 check yes
fix             1 all nve
fix             2 all deform 2 x final 0.0 5.4 y scale 0.95 z vel 0.2
thermo_style    custom step temp pe etotal press pxx pyy pzz lx ly lz vol
thermo          2
run             200
unfix           2
fix             3 all deform 1 x trate 0.05 y wiggle 0.3 0.5 z volume units box
run             100
unfix           3
fix             4 all deform 3 x delta -0.2 0.1 y erate -0.02 remap none units box
run             100
"""


def test_orthogonal_styles_match_lammps(tmp_path):
    """final (lattice units), scale every 2 steps, vel; then trate, wiggle and a volume-held z
    in box units; then delta and erate with remap none: rows, box and positions by id."""
    ref, ours, lmp, sim = _both(tmp_path, ORTHO)
    assert len(ref) == len(ours) == 203
    assert ours[:100] == ref[:100]
    assert ours == ref
    lo, hi = lmp.extract_box()[:2]
    np.testing.assert_allclose(sim.box.lo, lo, rtol=0, atol=1e-12)
    np.testing.assert_allclose(sim.box.hi, hi, rtol=0, atol=1e-12)
    np.testing.assert_allclose(sim.positions, lammps_by_id(lmp, "x"), rtol=0, atol=1e-8)
    lmp.close()


TILTED = """
units           lj
lattice         fcc 0.8442
region          box prism 0 4 0 4 0 4 0.5 -0.3 0.2
create_box      1 box
create_atoms    1 box
mass            1 1.0
velocity        all create 1.0 87287 loop geom
pair_style      lj/cut 2.5
pair_coeff      1 1 1.0 1.0 2.5
variable        len equal 0.3*sin(0.1*step)
variable        rate equal 0.3*0.1*cos(0.1*step)/0.005
fix             1 all nve
fix             2 all deform 1 xz vel 0.4 yz final -0.5 x variable v_len v_rate flip no
compute         td all temp/deform
thermo_style    custom step temp c_td pe press pxz pyz lx xz yz vol
thermo          4
run             200
"""


def test_tilts_and_variable_remap_x_match_lammps(tmp_path):
    """Tilt styles vel and final, a variable length, remap x, and temp/deform reading the
    variable's rate (rows), in a prism with all three tilts."""
    ref, ours, lmp, sim = _both(tmp_path, TILTED)
    lmp.close()
    assert len(ref) == len(ours) == 51
    assert ours == ref


BASE = """
units lj
lattice fcc 0.8442
region box {region}
boundary {bnd}
create_box 1 box
create_atoms 1 box
mass 1 1.0
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
"""
PRISM = "prism 0 3 0 3 0 3 0 0 0"
REFUSALS = [
    ("block 0 3 0 3 0 3", "p p p", "fix 1 all deform 1 xy erate 0.1", "Fix deform tilt factors require triclinic box"),
    ("block 0 3 0 3 0 3", "p p s", "fix 1 all deform 1 z erate 0.1",
     "Cannot use fix deform on a shrink-wrapped boundary"),
    (PRISM, "p p p", "fix 1 all deform 0 xy erate 0.1", "Fix deform Nevery must be > 0"),
    (PRISM, "p p p", "fix 1 all deform 1 xy trate 0.1\nfix 2 all nve\nrun 1",
     "Cannot use fix deform trate on a box with zero tilt"),
    (PRISM, "p p p", "fix 1 all deform 1 x volume", "Fix deform volume setting is invalid"),
    (PRISM, "p p p", "fix 1 all deform 1 x erate -100\nfix 2 all nve\nrun 10",
     "Final box dimension due to fix deform is < 0.0"),
    (PRISM, "p p p", "fix 1 all deform 1 yz erate 30 xy erate 0.1\nfix 2 all nve\nrun 10",
     "Fix deform is changing yz too much with xy"),
    (PRISM, "p p p", "fix 1 all deform 1 xy erate 0.1\nfix 3 all deform 1 x erate 0.1\nfix 2 all nve\nrun 1",
     "More than one fix deform"),
    (PRISM, "p p p", "fix 1 all deform 1 xy erate 0.1 remap q", "Illegal fix deform remap command: q"),
    (PRISM, "p p p", "fix 1 all deform 1 xy erate", "Illegal fix deform erate command: missing argument(s)"),
    (PRISM, "p p p", "fix 1 all deform 1 xy bogus 1", "Illegal fix deform command argument: bogus"),
    (PRISM, "p p p", "fix 1 all deform 1 xy erate 0.1 units q", "Illegal fix deform units command: q"),
    (PRISM, "p p p", "fix 1 all deform 1 x erate 0.1 couple xy", "Unknown fix deform keyword: couple"),
    (PRISM, "p p p", "fix 1 all deform 1 x wiggle 1 0", "Illegal fix deform wiggle period, must be positive"),
    (PRISM, "p p p", "fix 1 all deform 1 x variable v_a v_b\nfix 2 all nve\nrun 1",
     "Variable name a for fix deform does not exist"),
    (PRISM, "p p p", "variable a string hello\nvariable b equal 2\nfix 1 all deform 1 x variable v_a v_b\nfix 2 all nve\nrun 1",
     "Variable a for fix deform is invalid style"),
    (PRISM, "p p p", "fix 2 all nvt/sllod temp 1 1 0.1\nrun 1", "Using fix nvt/sllod with no fix deform defined"),
    (PRISM, "p p p", "fix 1 all deform 1 xy erate 0.1\nfix 2 all nvt/sllod temp 1 1 0.1\nrun 1",
     "Using fix nvt/sllod with inconsistent fix deform remap option"),
    (PRISM, "p p p", "fix 1 all deform 1 xy erate 0.1 remap v\nfix 2 all nvt/sllod temp 1 1 0.1 iso 1 1 1",
     "Pressure control can not be used with fix nvt/sllod"),
    (PRISM, "p p p", "fix 1 all deform 1 xy erate 0.1 remap v\nfix 2 all nvt/sllod temp 1 1 0.1\n"
     "compute t all temp\nfix_modify 2 temp t\nrun 1", "Temperature for fix nvt/sllod does not have a bias"),
    (PRISM, "p p p", "compute t all temp/deform 1", "Illegal compute temp/deform command"),
]


@pytest.mark.parametrize("region,bnd,tail,msg", REFUSALS, ids=[r[3][:40] for r in REFUSALS])
def test_refusals_are_lammps_one_liners(tmp_path, region, bnd, tail, msg):
    text = BASE.format(region=region, bnd=bnd) + tail + "\n"
    with pytest.raises(Exception) as lerr:
        lammps_run(text)
    assert msg in str(lerr.value)  # the words of the LAMMPS these tests run against
    with pytest.raises(mdgpu.MdgpuError) as err:
        mdgpu.Simulation.from_lammps(write(tmp_path, text), backend="cpu")
    assert str(err.value).endswith(msg)


SETUP_WRAP = """
units           lj
dimension       2
lattice         sq2 0.6
region          box prism 0 8 0 8 -0.1 0.1 0.0 0.0 0.0
create_box      1 box
create_atoms    1 box
pair_style      lj/cut 2.5
pair_coeff      * * 1 1
mass            * 1.0
velocity        all create 1.0 97287
fix             1 all nve
fix             3 all enforce2d
thermo          50
run             200
unfix           1
velocity        all scale 1.0
fix             1 all nvt/sllod temp 1.0 1.0 0.1
fix             2 all deform 1 xy erate 0.3 remap v
compute         usual all temp
compute         tilt all temp/deform
thermo_style    custom step temp c_usual pe etotal press pxy
thermo_modify   temp tilt
thermo          5
run             20
"""


def test_setup_wrap_remaps_velocities_of_the_new_deform(tmp_path):
    """Atoms beyond a y face at the end of a run without fix deform are wrapped by the next
    run's set-up, after fix deform remap v has set the streaming rate (LAMMPS's init before
    pbc()): they take -h_rate with them, so c_usual at the first row is not 1 (examples/
    VISCOSITY in.nemd.2d's second run)."""
    ref, ours, lmp, sim = _both(tmp_path, SETUP_WRAP)
    lmp.close()
    first = [r for r in ref if r.split()[0] == "200"][-1]
    assert float(first.split()[2]) != 1.0  # some atom did cross: the case tests something
    assert ours == ref
