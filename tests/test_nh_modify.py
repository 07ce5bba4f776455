"""fix npt / nph with another box-changing fix and with fix_modify, against LAMMPS in the same
process: fix deform's tilt on a prism under an iso / aniso barostat (the barostat's remap
starts from the deformed box, as LAMMPS's reads domain's h), and fix_modify temp / press.
The cuda backend's side is tests/cuda_sim_nhmodify.py (run by test_cuda_simulator.py)."""
import pytest

import mdgpu
from conftest import lammps_run, write
from test_npt import thermo_rows

# 256 atoms in a 4x4x4 fcc prism
PRISM = """
units lj
lattice fcc 0.8442
region box prism 0 4 0 4 0 4 0.4 0 0
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.2 4711 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
"""


def _rows(tmp_path, text, backend="cpu"):
    lammps_run(text, log=str(tmp_path / "log.lammps")).close()
    path = write(tmp_path, text)
    sim = mdgpu.Simulation.from_lammps(str(path), backend=backend, log=str(tmp_path / "log.mdgpu"))
    sim.close()
    return (thermo_rows(open(tmp_path / "log.lammps").read()), thermo_rows(open(tmp_path / "log.mdgpu").read()),
            sim)


@pytest.mark.parametrize("couple,backend", [("iso", "cpu"), ("aniso", "cpu"), ("iso", "reference")])
def test_nph_with_deform_tilt_matches_lammps(tmp_path, couple, backend):
    text = PRISM + f"""
fix 1 all nph {couple} 1.0 1.0 2.0
fix 2 all deform 1 xy erate 0.05 remap x
thermo_style custom step temp pe press pxy lx xy vol
thermo 1
run 50
"""
    ref, ours, sim = _rows(tmp_path, text, backend)
    assert len(ref) == len(ours) == 51
    assert ours == ref
    assert sim.box.xy > 0.4 * sim.box.lengths[0] / 4  # the tilt grew with the deform


BLOCK = """
units lj
lattice fcc 0.8442
region box block 0 4 0 4 0 4
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.2 4711 loop geom
velocity all set 0.5 NULL NULL sum yes
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
compute c1 all {comp}
compute p1 all pressure c1
group half id <= 100
compute h half temp
"""


# a drift along x: temp/com's bias (and temp/partial's x) is kept out of both the thermostat's
# and the barostat's velocity scaling, and out of the barostat's pressure
@pytest.mark.parametrize("comp,fix,modify", [
    ("temp/com", "npt temp 1.2 1.2 0.5 iso 1.0 1.0 2.0", "temp c1"),
    ("temp/partial 0 1 1", "npt temp 1.2 1.2 0.5 iso 1.0 1.0 2.0", "temp c1 press p1"),
    ("temp/com", "nph iso 1.0 1.0 2.0", "temp c1"),
])
def test_fix_modify_temp_press_matches_lammps(tmp_path, comp, fix, modify):
    text = BLOCK.format(comp=comp) + f"""
fix 1 all {fix}
fix_modify 1 {modify}
thermo_style custom step temp c_c1 pe press pxx pyy lx vol ecouple
thermo 5
run 50
"""
    ref, ours, _ = _rows(tmp_path, text)
    assert len(ref) == len(ours) == 11
    assert ours == ref


@pytest.mark.parametrize("modify,message", [
    ("temp nope", "Could not find fix_modify temperature ID nope"),
    ("temp p1", "Fix_modify temperature ID p1 does not compute temperature"),
    ("press nope", "Could not find fix_modify pressure ID nope"),
    ("press c1", "Fix_modify pressure ID c1 does not compute pressure"),
])
def test_fix_modify_refusals(tmp_path, modify, message):
    text = BLOCK.format(comp="temp/com") + f"""
fix 1 all npt temp 1.2 1.2 0.5 iso 1.0 1.0 2.0
fix_modify 1 {modify}
run 0
"""
    from conftest import script_error
    assert message in script_error(write(tmp_path, text))


def test_fix_modify_temp_warns_for_a_group(tmp_path):
    text = BLOCK.format(comp="temp/com") + """
fix 1 all npt temp 1.2 1.2 0.5 iso 1.0 1.0 2.0
fix_modify 1 temp h
run 0
"""
    mdgpu.Simulation.from_lammps(str(write(tmp_path, text)), backend="cpu", log=str(tmp_path / "log.mdgpu")).close()
    assert "WARNING: Temperature for fix modify is not for group all" in open(tmp_path / "log.mdgpu").read()


# fix npt (or press/berendsen) on x and y, fix deform on z of an orthogonal box: the
# barostat's pressure and omega_dot (dilation) read the volume with the deformed z (LAMMPS's domain), and the barostat's
# remap keeps deform's z (on cuda the host box lags the device's between syncs)
@pytest.mark.parametrize("baro,deform", [
    ("npt temp 1.2 1.2 0.5 x 1.0 1.0 1.0 y 1.0 1.0 1.0", "z erate 0.05"),
    ("npt temp 1.2 1.2 0.5 x 1.0 1.0 1.0 y 1.0 1.0 1.0", "z final 0.0 7.0"),
    ("press/berendsen x 1.0 1.0 1.0 y 1.0 1.0 1.0\nfix 3 all nve", "z erate 0.05"),
])
def test_barostat_xy_with_deform_z_matches_lammps(tmp_path, baro, deform):
    text = BLOCK.format(comp="temp") + f"""
fix 1 all {baro}
fix 2 all deform 1 {deform} remap x
thermo_style custom step temp pe press lx ly lz
thermo 1
run 50
"""
    ref, ours, sim = _rows(tmp_path, text)
    assert len(ref) == len(ours) == 51
    assert ours == ref
    assert ref[-1].split()[-3:] != ref[0].split()[-3:]


# LAMMPS's Domain::init: two fixes changing one box parameter (x y z yz xz xy, checked in
# that order) are refused at a run's set-up, with LAMMPS's own text
@pytest.mark.parametrize("box,fixes", [
    ("block 0 4 0 4 0 4", "fix 1 all npt temp 1.2 1.2 0.5 x 1.0 1.0 1.0\nfix 2 all deform 1 x erate 0.01"),
    ("block 0 4 0 4 0 4", "fix 1 all nph aniso 1.0 1.0 1.0\nfix 2 all deform 1 z erate 0.01\nfix 3 all nve"),
    ("block 0 4 0 4 0 4", "fix 1 all nve\nfix 2 all press/berendsen y 1.0 1.0 1.0\nfix 3 all deform 1 y erate 0.01"),
    ("block 0 4 0 4 0 4", "fix 1 all nph iso 1.0 1.0 1.0\nfix 2 all press/berendsen iso 1.0 1.0 1.0"),
    ("block 0 4 0 4 0 4", "fix 1 all nve\nfix 2 all box/relax z 0.0\nfix 3 all deform 1 z erate 0.01"),
    ("prism 0 4 0 4 0 4 0.4 0 0", "fix 1 all nph x 1.0 1.0 1.0 xy 0.0 0.0 1.0\nfix 2 all deform 1 xy erate 0.01"),
])
def test_two_fixes_on_one_box_parameter_refused_as_lammps(tmp_path, box, fixes):
    text = PRISM.replace("region box prism 0 4 0 4 0 4 0.4 0 0", f"region box {box}") + fixes + "\nrun 0\n"
    with pytest.raises(Exception) as lmp_err:
        lammps_run(text).close()
    from conftest import script_error
    where, ours = script_error(write(tmp_path, text)).split(" run: ")
    assert where.endswith(f"in.test:{text.count(chr(10))}:")  # the run command's line
    assert ours.startswith("Must not have multiple fixes change box parameter ")
    assert ours in str(lmp_err.value)
