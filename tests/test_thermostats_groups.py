"""Thermostats, groups, velocity styles, random creation against LAMMPS (same process)."""
import os

import numpy as np
import pytest

import mdgpu
from conftest import INPUTS, lammps_by_id, lammps_run, mdgpu_run, script_error, write


def thermo_rows(text):
    out, on = [], False
    for line in text.splitlines():
        if line.lstrip().startswith("Step"):
            on = True
        elif line.startswith("Loop time"):
            on = False
        if on:
            out.append(line)
    return out


def rows_of_both(tmp_path, name, variables):
    text = "".join(f"variable {k} index {v}\n" for k, v in variables.items()) + \
        open(os.path.join(INPUTS, name)).read()
    lammps_run(text, log=str(tmp_path / "log.lammps")).close()
    mdgpu.Simulation.from_lammps(os.path.join(INPUTS, name), variables=variables, backend="cpu",
                                 log=str(tmp_path / "log.mdgpu")).close()
    return (thermo_rows(open(tmp_path / "log.lammps").read()),
            thermo_rows(open(tmp_path / "log.mdgpu").read()))


@pytest.mark.parametrize("name,variables", [
    ("in.nvt", {"steps": 100}),
    ("in.nvt", {"steps": 100, "tstop": 2.0}),     # temperature ramp
    ("in.langevin", {"steps": 100}),              # same RanMars stream on the same atoms
])
def test_thermostat_rows_digit_for_digit(tmp_path, name, variables):
    ref, ours = rows_of_both(tmp_path, name, variables)
    assert len(ref) == 12
    assert ours == ref


GROUPS = """
units lj
lattice fcc 0.8442
region box block 0 5 0 5 0 5
create_box 2 box
create_atoms 1 box
mass * 1.0
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0
region slab block INF INF INF INF 0 1
region ball sphere 4 4 4 2.5 units box
region tube cylinder z 2 2 1.5 INF INF side out
group wall region slab
group mobile subtract all wall
group inball region ball
group outtube region tube
group picked id 1:20:3 100 250
group range id <> 5 9
group both union picked range
group common intersect mobile inball
displace_atoms mobile random 0.1 0.1 0.1 8721
displace_atoms inball move 0.05 0 -0.02 units box
velocity mobile create 1.5 4433 dist gaussian loop local
velocity wall set 0.5 NULL 0
velocity outtube ramp vx 0 1 z 0 5 sum yes
velocity mobile scale 2.0
velocity common zero angular
velocity inball zero linear
"""


def test_groups_regions_velocity_styles_match_lammps(tmp_path):
    lmp = lammps_run(GROUPS + "run 0\n")
    sim = mdgpu_run(tmp_path, GROUPS + "run 0\n")
    np.testing.assert_allclose(sim.positions, lammps_by_id(lmp, "x"), rtol=0, atol=1e-13)
    np.testing.assert_allclose(sim.velocities, lammps_by_id(lmp, "v"), rtol=0, atol=1e-13)
    ids = sim.state.ids
    assert sorted(ids[sim.state.in_group(sim.groups.bit("picked"))]) == [1, 4, 7, 10, 13, 16, 19, 100, 250]
    assert sorted(ids[sim.state.in_group(sim.groups.bit("range"))]) == [5, 6, 7, 8, 9]


def test_frozen_wall_stays_and_matches_lammps(tmp_path):
    text = GROUPS + "fix 1 mobile nve\nthermo 10\nrun 40\n"
    lmp = lammps_run(text)
    sim = mdgpu_run(tmp_path, text)
    wall = sim.state.in_group(sim.groups.bit("wall"))[np.argsort(sim.state.ids)]
    np.testing.assert_allclose(sim.positions, lammps_by_id(lmp, "x"), rtol=0, atol=1e-10)
    x0 = lammps_run(GROUPS + "run 0\n")
    np.testing.assert_array_equal(sim.positions[wall], lammps_by_id(x0, "x")[wall])


def test_create_atoms_random_matches_lammps(tmp_path):
    text = """
units lj
lattice fcc 0.8442
region box block 0 5 0 5 0 5
create_box 2 box
region r sphere 4 4 4 3 units box
create_atoms 2 random 50 4821 r overlap 0.9 maxtry 50
create_atoms 1 random 20 777 NULL
mass * 1.0
"""
    lmp = lammps_run(text)
    sim = mdgpu_run(tmp_path, text)
    assert sim.state.natoms == lmp.get_natoms() == 49  # 21 of the 50 did not fit: LAMMPS's count too
    np.testing.assert_array_equal(sim.positions, lammps_by_id(lmp, "x"))
    np.testing.assert_array_equal(sim.state.types[np.argsort(sim.state.ids)], lammps_by_id(lmp, "type"))


def test_temp_rescale_and_momentum_match_lammps(tmp_path):
    text = open(os.path.join(INPUTS, "in.nvt")).read().replace(
        "fix             1 all nvt temp ${t} ${tstop} 0.5",
        "fix 1 all nve\nfix 2 all temp/rescale 10 ${t} ${tstop} 0.02 0.5\nfix 3 all momentum 5 linear 1 1 0 angular")
    text = "variable steps index 100\n" + text
    lammps_run(text, log=str(tmp_path / "log.lammps")).close()
    mdgpu_run(tmp_path, text, log=str(tmp_path / "log.mdgpu")).close()
    ref = thermo_rows(open(tmp_path / "log.lammps").read())
    ours = thermo_rows(open(tmp_path / "log.mdgpu").read())
    assert len(ref) == 12 and ours == ref


def test_ramp_over_two_runs_with_start_stop_matches_lammps(tmp_path):
    text = open(os.path.join(INPUTS, "in.nvt")).read().replace(
        "run             ${steps}", "run 50 start 0 stop 100 post no\nrun 50 start 0 stop 100 pre no")
    text = "variable steps index 100\nvariable tstop index 2.0\n" + text
    lammps_run(text, log=str(tmp_path / "log.lammps")).close()
    mdgpu_run(tmp_path, text, log=str(tmp_path / "log.mdgpu")).close()
    ref = thermo_rows(open(tmp_path / "log.lammps").read())
    assert len(ref) == 14 and thermo_rows(open(tmp_path / "log.mdgpu").read()) == ref


def test_thermo_variables_and_derived_keywords(tmp_path):
    text = open(os.path.join(INPUTS, "in.nvt")).read().replace(
        "thermo_style    custom step temp pe ke etotal press ecouple econserve",
        "variable tk equal temp*1000\nvariable pv equal press*vol/atoms\n"
        "thermo_style custom step v_tk pe v_pv enthalpy density lx zhi econserve")
    text = "variable steps index 20\n" + text
    lammps_run(text, log=str(tmp_path / "log.lammps")).close()
    sim = mdgpu_run(tmp_path, text, log=str(tmp_path / "log.mdgpu"))
    sim.close()
    ref = thermo_rows(open(tmp_path / "log.lammps").read())
    assert thermo_rows(open(tmp_path / "log.mdgpu").read()) == ref
    # enthalpy = pe + ke + P V / N (norm yes), ke = T dof / 2N: the columns must agree
    n = sim.state.natoms
    ke = 0.5 * (sim.thermo["v_tk"] / 1000.0) * (3 * n - 3) / n
    np.testing.assert_allclose(sim.thermo["Enthalpy"], sim.thermo["PotEng"] + ke + sim.thermo["v_pv"], rtol=1e-12)
    assert sim.thermo["v_tk"][0] == pytest.approx(1000.0 * 1.0, rel=1e-12)


GROUP_HEAD = """units lj
lattice fcc 0.8442
region box block 0 3 0 3 0 3
create_box 1 box
create_atoms 1 box
mass 1 1.0
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0
"""
NEW_COMMAND_ERRORS = [
    ("group g\n", "group", "missing arguments (usage: group NAME type|id|region|delete|union|subtract|intersect ...)"),
    ("group g type\n", "group", "missing type list"),
    ("group g region nowhere\n", "group", "region nowhere does not exist"),
    ("group g molecule 1\n", "group", "group style molecule is not supported by mdgpu"),
    ("group g bogus 1\n", "group", "unknown group style bogus"),
    ("group all type 1\n", "group", "cannot redefine group all"),
    ("group g union nosuch\n", "group", "could not find group ID nosuch"),
    ("fix 1 all nvt temp 1 1\n", "fix", "missing arguments (usage: fix ID GROUP nvt temp TSTART TSTOP TDAMP "
                                        "[tchain N] [tloop N] [drag D])"),
    ("fix 1 all nvt temp 1 1 0.5 tchain\n", "fix", "missing value for keyword tchain"),
    ("fix 1 all nvt temp 1 1 0.5 bogus 2\n", "fix", "unknown keyword bogus (usage: fix ID GROUP nvt temp TSTART "
                                                     "TSTOP TDAMP [tchain N] [tloop N] [drag D])"),
    ("fix 1 all nvt iso 1 1 0.5\n", "fix", "fix nvt keyword iso is not supported by mdgpu (barostats)"),
    ("fix 1 all nvt temp 1 1 -0.5\n", "fix", "Tdamp must be positive"),
    ("fix 1 nogroup nvt temp 1 1 0.5\n", "fix", "could not find group ID nogroup"),
    ("fix 1 all langevin 1 1 0.5\n", "fix", "missing arguments (usage: fix ID GROUP langevin TSTART TSTOP DAMP SEED "
                                          "[zero yes|no] [scale TYPE RATIO] [tally yes|no] [gjf no|vhalf|vfull])"),
    ("fix 1 all langevin 1 1 0.5 0\n", "fix", "random seed must be in 1..900000000, got 0"),
    ("fix 1 all langevin 1 1 0.5 5 angmom 3\n", "fix", "fix langevin keyword angmom is not supported by mdgpu"),
    ("fix 1 all temp/rescale 10 1 1 0.1 1.5\n", "fix", "fraction must be between 0 and 1, got 1.5"),
    ("fix 1 all momentum 0 linear 1 1 1\n", "fix", "N must be a positive integer"),
    ("fix 1 all momentum 10\n", "fix", "fix momentum needs linear or angular"),
    ("fix 1 all momentum 10 linear 1 2 1\n", "fix", "linear flags must be 0 or 1"),
    ("fix 1 all nve\nfix 1 all nvt temp 1 1 0.5\n", "fix", "fix ID 1 is already in use by a fix nve; unfix it first"),
    ("velocity all set 1 0\n", "velocity", "missing arguments (usage: velocity GROUP set VX VY VZ)"),
    ("velocity all ramp vq 0 1 z 0 1\n", "velocity", "expected vx, vy or vz, got 'vq'"),
    ("velocity all zero spin\n", "velocity", "expected linear or angular, got 'spin'"),
    ("velocity all set 1 0 0 frob 1\n", "velocity", "unknown velocity keyword frob"),
    ("velocity none create 1 5\n", "velocity", "could not find group ID none"),
    ("region s sphere 0 0 0\n", "region", "missing arguments (usage: region ID sphere x y z radius)"),
    ("region c cylinder w 0 0 1 0 1\n", "region", "cylinder axis must be x, y or z, got 'w'"),
    ("region c cylinder z 0 0 -1 0 1\n", "region", "cylinder radius must not be negative, got -1"),
    ("displace_atoms all spin 1 1 1\n", "displace_atoms", "unknown displace_atoms style spin"),
    ("displace_atoms all random 1 1 1\n", "displace_atoms", "missing arguments (usage: displace_atoms GROUP random "
                                                            "DX DY DZ SEED)"),
    ("create_atoms 1 random 10\n", "create_atoms", "missing arguments (usage: create_atoms TYPE random N SEED "
                                                   "REGION-ID|NULL)"),
    ("create_atoms 1 random 10 5 NULL overlap -1\n", "create_atoms", "overlap distance must be positive, got -1"),
    ("run 10 start 5\n", "run", "run start 5 is after the first step of the run (0)"),
    ("run 10 stop 5\n", "run", "run stop 5 is before the last step of the run (10)"),
    ("write_data out.data pair ij\n", "write_data", "write_data pair ii|ij is not supported by mdgpu (it picks the form)"),
]


@pytest.mark.parametrize("extra,cmd,reason", NEW_COMMAND_ERRORS)
def test_new_command_errors(tmp_cwd, extra, cmd, reason):
    path = write(tmp_cwd, GROUP_HEAD + extra)
    assert script_error(path) == f"{path}:{GROUP_HEAD.count(chr(10)) + extra.count(chr(10))}: {cmd}: {reason}"


@pytest.mark.parametrize("fix", ["fix 1 all nvt temp 1.5 1.5 0.2",
                                 "fix 1 all nve\nfix 2 all langevin 1.5 1.5 0.2 7741"])
def test_thermostat_holds_the_target_temperature(tmp_path, fix):
    """Short CI version of validation/thermostat_stats.py: 500 atoms started at T = 0.5."""
    text = open(os.path.join(INPUTS, "in.nvt")).read().replace(
        "fix             1 all nvt temp ${t} ${tstop} 0.5", fix).replace(
        "region          box block 0 10 0 10 0 10", "region          box block 0 5 0 5 0 5").replace(
        "velocity        all create 1.0 5287287 loop geom", "velocity        all create 0.5 5287287 loop geom")
    text = "variable steps index 6000\n" + text
    sim = mdgpu_run(tmp_path, text)
    temp = sim.thermo["Temp"][len(sim.thermo["Temp"]) // 6:]   # drop the first 1000 steps
    blocks = temp[: len(temp) // 10 * 10].reshape(10, -1).mean(axis=1)
    mean, err = blocks.mean(), blocks.std(ddof=1) / np.sqrt(10)
    assert abs(sim.thermo["Temp"][0] - 0.5) < 1e-12
    assert abs(mean - 1.5) <= 3.0 * err + 1e-3, (mean, err)
    assert err < 0.02
