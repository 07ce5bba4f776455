"""fix langevin's scale, tally and gjf keywords against LAMMPS (same process): printed thermo rows
digit for digit (ecouple, econserve and f_ID included), final positions and velocities, and
LAMMPS's refusals. A 108-atom two-type LJ liquid, 50 steps."""
import numpy as np
import pytest

from conftest import lammps_by_id, lammps_run, mdgpu_run, script_error, write

BASE = """
units lj
lattice fcc 0.8442
region box block 0 3 0 3 0 3
create_box 2 box
create_atoms 1 box
set type 1 type/fraction 2 0.5 8812
mass 1 1.0
mass 2 2.0
velocity all create 1.2 4711 loop geom
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0 2.5
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
{fix}
thermo_style custom step temp pe etotal press ecouple econserve f_2
thermo 10
run 50
"""

# real units: the unit constants in gjf's set-up and vfull velocity (ftm2v), a ramp, two runs
REAL = """
units real
lattice fcc 5.3
region box block 0 3 0 3 0 3
create_box 1 box
create_atoms 1 box
mass 1 39.95
velocity all create 100 4711 loop geom
pair_style lj/cut 8.5
pair_coeff * * 0.238 3.405
neighbor 2.0 bin
timestep 5.0
{fix}
thermo_style custom step temp pe etotal ecouple econserve f_2
thermo 10
run 30
run 20
"""


def rows(log):
    out, on = [], False
    for line in open(log).read().splitlines():
        if line.lstrip().startswith("Step"):
            on = True
        elif line.startswith("Loop time"):
            on = False
        if on:
            out.append(line)
    return out


def both(tmp_path, text):
    lmp = lammps_run(text, log=str(tmp_path / "log.lammps"))
    sim = mdgpu_run(tmp_path, text, log=str(tmp_path / "log.mdgpu"))
    sim.close()
    return lmp, sim, rows(tmp_path / "log.lammps"), rows(tmp_path / "log.mdgpu")


CASES = {
    "scale_tally": "fix 1 all nve\nfix 2 all langevin 1.0 1.0 0.5 48279 scale 1 2.5 scale 2 0.5 tally yes",
    "scale_repeated": "fix 1 all nve\nfix 2 all langevin 1.0 1.4 0.5 48279 scale 2 4.0 scale 2 0.25",
    "tally_zero": "fix 1 all nve\nfix 2 all langevin 1.0 1.0 0.5 48279 tally yes zero yes",
    "gjf_vfull": "fix 2 all langevin 1.0 1.0 0.5 48279 gjf vfull\nfix 1 all nve",
    "gjf_vhalf": "fix 2 all langevin 1.0 1.0 0.5 48279 gjf vhalf\nfix 1 all nve",
    "gjf_vhalf_tally": "fix 2 all langevin 1.0 1.2 0.5 48279 gjf vhalf tally yes scale 2 3.0\nfix 1 all nve",
    "gjf_vfull_zero": "fix 2 all langevin 1.0 1.0 0.5 48279 gjf vfull zero yes\nfix 1 all nve",
    "gjf_vfull_zero_tally": "fix 2 all langevin 1.0 1.0 0.5 48279 gjf vfull zero yes tally yes\nfix 1 all nve",
}


@pytest.mark.parametrize("name", list(CASES))
def test_langevin_keywords_rows_equal_lammps(tmp_path, name):
    lmp, sim, ref, ours = both(tmp_path, BASE.format(fix=CASES[name]))
    assert len(ref) == 7
    assert ours == ref
    np.testing.assert_allclose(sim.velocities, lammps_by_id(lmp, "v"), rtol=0, atol=1e-11)
    np.testing.assert_allclose(sim.positions, lammps_by_id(lmp, "x"), rtol=0, atol=1e-11)
    if "tally" in name:  # the tally is not trivially zero, f_2 is ecouple, and econserve holds
        assert abs(sim.thermo["Ecouple"][-1]) > 1e-3
        assert sim.thermo["f_2"][-1] == sim.thermo["Ecouple"][-1]
        drift = np.abs(sim.thermo["Econserve"] - sim.thermo["Econserve"][0]).max()
        if "vhalf" not in name:  # vhalf's rows show half-step velocities: its KE is not the step's
            assert drift < 0.1 * np.abs(sim.thermo["Ecouple"]).max(), drift
        assert sim.fixes[1 if sim.fixes[0].style == "nve" else 0].conserves_energy
    else:
        assert np.all(sim.thermo["Ecouple"] == 0.0) and np.all(sim.thermo["f_2"] == 0.0)


@pytest.mark.parametrize("fix", ["fix 2 all langevin 100 120 200 5 gjf vfull tally yes\nfix 1 all nve",
                                 "fix 2 all langevin 100 100 200 5 gjf vhalf tally yes zero yes\nfix 1 all nve",
                                 "fix 1 all nve\nfix 2 all langevin 100 120 200 5 tally yes"])
def test_langevin_keywords_real_units_two_runs(tmp_path, fix):
    """ftm2v != 1, and a second run: LAMMPS restarts the tally where f_ID is read at a run's
    first step (with gjf that first value is not zero)."""
    lmp, sim, ref, ours = both(tmp_path, REAL.format(fix=fix))
    assert len(ref) == 5 + 4
    assert ours == ref
    np.testing.assert_allclose(sim.velocities, lammps_by_id(lmp, "v"), rtol=0, atol=1e-13)


def test_tally_unread_at_the_first_step_keeps_accumulating(tmp_path):
    """Without ecouple/econserve/f_ID in the first run's rows, LAMMPS's sum is never restarted:
    the second run's f_2 carries the first run's work."""
    text = BASE.format(fix=CASES["tally_zero"]).replace(
        "thermo_style custom step temp pe etotal press ecouple econserve f_2\nthermo 10\nrun 50\n",
        "thermo_style custom step temp pe\nthermo 10\nrun 30\n"
        "thermo_style custom step temp pe ecouple econserve f_2\nrun 20 start 0\n")
    lmp, sim, ref, ours = both(tmp_path, text)
    assert ours == ref
    assert abs(sim.thermo_runs[1]["f_2"][0]) > 1e-3


REFUSALS = [
    ("fix 1 all nve\nfix 2 all langevin 1 1 0.5 5 gjf vhalf\nrun 0\n", "run",
     "Fix langevin gjf should come before fix nve"),
    ("fix 2 all langevin 1 1 0.0025 5 gjf vfull\nfix 1 all nve\nrun 0\n", "run",
     "Fix langevin gjf cannot have t_period equal to dt/2"),
    ("fix 2 all langevin 1 1 0.5 5 gjf yes\n", "fix", "Illegal fix langevin command"),
    ("fix 2 all langevin 1 1 0.5 5 gjf\n", "fix", "Illegal fix langevin command"),
    ("fix 2 all langevin 1 1 0.5 5 scale 3 1.0\n", "fix", "Illegal fix langevin command"),
    ("fix 2 all langevin 1 1 0.5 5 scale 0 1.0\n", "fix", "Illegal fix langevin command"),
    ("fix 2 all langevin 1 1 0.5 5 scale 1\n", "fix", "Illegal fix langevin command"),
    ("fix 2 all langevin 1 1 0.5 5 scale 1 x\n", "fix",
     "Expected floating point parameter instead of 'x' in input script or data file"),
    ("fix 2 all langevin 1 1 0.5 5 tally maybe\n", "fix",
     "Expected boolean parameter instead of 'maybe' in input script or data file"),
    ("fix 2 all langevin 1 1 0.5 5 angmom 3\n", "fix", "fix langevin keyword angmom is not supported by mdgpu"),
    ("fix 2 all langevin 1 1 0.5 5 omega yes\n", "fix", "fix langevin keyword omega is not supported by mdgpu"),
]


@pytest.mark.parametrize("extra,cmd,reason", REFUSALS)
def test_langevin_keyword_refusals(tmp_cwd, extra, cmd, reason):
    head = BASE.split("{fix}")[0]
    path = write(tmp_cwd, head + extra)
    line = (head + extra).count("\n")
    assert script_error(path) == f"{path}:{line}: {cmd}: {reason}"
    if reason.startswith(("Fix langevin", "Illegal", "Expected")):  # LAMMPS refuses them too
        with pytest.raises(Exception, match=reason.replace("(", r"\(").replace(")", r"\)")):
            lammps_run(head + extra)


def test_gjf_without_fix_nve_and_no_keywords_run(tmp_path):
    """gjf with no time integrator at all is LAMMPS's to allow (atoms only get the gjf set-up
    and end-of-step velocities); `angmom no` / `omega no` / `gjf no` are plain langevin."""
    text = BASE.format(fix="fix 2 all langevin 1.0 1.0 0.5 48279 gjf vhalf").replace("run 50", "run 10")
    lmp, sim, ref, ours = both(tmp_path, text)
    assert ours == ref
    plain = BASE.format(fix="fix 1 all nve\nfix 2 all langevin 1.0 1.0 0.5 48279 angmom no omega no gjf no tally no")
    lmp, sim, ref, ours = both(tmp_path, plain)
    assert ours == ref


@pytest.mark.parametrize("fix", [CASES["tally_zero"], CASES["gjf_vfull_zero_tally"]])
def test_tally_across_run_0_and_an_unread_start(tmp_path, fix):
    """A restart of the sum read at a run 0 holds for a later run that does not read it at its
    first step (run ... start 0): f_2 at the end equals LAMMPS's extract_fix (raw energy)."""
    text = BASE.format(fix=fix).replace("run 50\n", "run 10\nrun 0\nthermo_style custom step temp\nrun 5\n"
                                        "thermo_style custom step f_2\nrun 5 start 0\n")
    lmp = lammps_run(text)
    sim = mdgpu_run(tmp_path, text)
    fix2 = next(f for f in sim.fixes if f.id == "2")
    assert fix2.compute_scalar() == pytest.approx(lmp.extract_fix("2", 0, 0), rel=1e-12)
