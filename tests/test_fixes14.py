"""fix temp/berendsen, temp/csvr, viscous, gravity, spring, spring/self, recenter and the flat
walls (wall/lj93, lj126, lj1043, harmonic) against LAMMPS (the lammps module, same process):
printed thermo rows character for character (ecouple and econserve included), the fixes'
global scalars and vectors (f_ID) against LAMMPS's, the refusals as one-line errors, the
reference backend against cpu, and the cuda backend under the CUDA simulator against cpu
(cuda_sim_fixes14.py, run by test_cuda_simulator.py)."""
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import INPUTS, lammps_run, mdgpu_run, script_error, write
from test_lammps_agreement import _thermo_rows

HERE = os.path.dirname(os.path.abspath(__file__))

# 500-atom fcc liquid with two corner groups.
LIQUID = """
units lj
lattice fcc 0.8442
region box block 0 5 0 5 0 5
create_box 1 box
create_atoms 1 box
mass 1 1.0
region r1 block 0 2 0 2 0 2
group g1 region r1
region r2 block 3 5 3 5 3 5
group g2 region r2
velocity all create 1.4 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve
{fixes}
thermo_style custom step temp pe ke etotal press ecouple econserve
thermo 10
run 100
"""

# Slab between walls in z (non-periodic), 2 types so the atoms' masses differ.
SLAB = """
units lj
boundary p p f
lattice fcc 0.7
region box block 0 4 0 4 0 5
create_box 2 box
region inner block INF INF INF INF 0.6 4.3
create_atoms 1 region inner
mass 1 1.0
mass 2 2.5
region half block 0 2 INF INF INF INF
set region half type 2
velocity all create 2.0 87287 loop geom
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0 2.5
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve
{fixes}
thermo_style custom step temp pe ke etotal press pzz
thermo 10
run 100
"""


def _rows_both(tmp_path, text):
    lmp_log = str(tmp_path / "log.lammps")
    lmp = lammps_run(text, log=lmp_log)
    ours = tmp_path / "log.mdgpu"
    sim = mdgpu_run(tmp_path, text, log=str(ours))
    return _thermo_rows(open(lmp_log).read()), _thermo_rows(ours.read_text()), lmp, sim


CASES = {
    "berendsen-ramp": "fix 2 all temp/berendsen 1.0 1.2 0.5",
    "berendsen-group": "fix 2 g1 temp/berendsen 0.8 0.8 0.1",
    "csvr": "fix 2 all temp/csvr 1.0 1.2 0.5 4928",
    # a small group: dof - 1 = 59 (odd: a gaussian plus a gamma deviate of order 29)
    "csvr-group": "fix 2 g1 temp/csvr 0.5 0.5 0.05 77",
    "viscous-scale": "fix 2 all viscous 0.5 scale 1 1.3",
    "gravity-vector": "fix 2 all gravity 0.3 vector 1 0 -1",
    "gravity-chute": "fix 2 g1 gravity 1.1 chute 26.0",
    "gravity-spherical": "fix 2 all gravity 0.7 spherical 30.0 120.0",
    "spring-tether-null": "fix 2 g1 spring tether 5.0 1.0 NULL 2.0 0.5",
    "spring-couple": "fix 2 g1 spring couple g2 3.0 4.0 4.0 4.0 0.0",
    "spring-self-xz": "fix 2 g1 spring/self 2.0 xz",
    "spring-self": "fix 2 all spring/self 0.5",
    "recenter-init": "fix 2 all recenter INIT INIT 2.0 units lattice",
    "recenter-fraction-shift": "fix 2 g1 recenter 0.5 NULL 0.25 shift all units fraction",
}


@pytest.mark.parametrize("fixes", list(CASES.values()), ids=list(CASES))
def test_liquid_rows_equal_lammps(tmp_path, fixes):
    ref, ours, _, _ = _rows_both(tmp_path, LIQUID.format(fixes=fixes))
    assert len(ref) == 12
    assert ours == ref


WALLS = {
    "lj93": "fix 2 all wall/lj93 zlo EDGE 1.0 1.0 2.5 zhi EDGE 1.5 1.0 1.2",
    "lj126": "fix 2 all wall/lj126 zlo EDGE 1.0 1.0 2.5 zhi EDGE 1.5 1.0 1.2",
    "lj1043": "fix 2 all wall/lj1043 zlo EDGE 1.0 1.0 2.5 zhi EDGE 1.5 1.0 1.2",
    "harmonic": "fix 2 all wall/harmonic zlo EDGE 1.0 1.0 2.5 zhi EDGE 1.5 1.0 1.2",
    "lattice-and-box": "fix 2 all wall/lj93 zhi 8.5 1.0 1.0 2.5 zlo 0.5 1.0 1.0 2.5 units box",
    "pbc-yes-x": "fix 2 all wall/harmonic xlo -0.5 2.0 1.0 1.0 zlo EDGE 1.0 1.0 2.5 zhi EDGE 1.0 1.0 2.5 pbc yes",
}


@pytest.mark.parametrize("fixes", list(WALLS.values()), ids=list(WALLS))
def test_wall_rows_and_f_id_equal_lammps(tmp_path, fixes):
    """Rows, and the fix's energy (f_ID) and per-wall forces (f_ID[m]) after the run."""
    ref, ours, lmp, sim = _rows_both(tmp_path, SLAB.format(fixes=fixes))
    assert len(ref) == 12
    assert ours == ref
    fix = next(f for f in sim.fixes if f.id == "2")
    e_ref = lmp.extract_fix("2", 0, 0)
    assert abs(e_ref) > 1e-3  # the walls act
    np.testing.assert_allclose(fix.compute_scalar(), e_ref, rtol=1e-10, atol=1e-12)
    for m in range(len(fix.walls)):
        np.testing.assert_allclose(fix.compute_vector(m), lmp.extract_fix("2", 0, 1, m), rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("fixes", ["fix 2 g1 spring tether 5.0 1.0 NULL 2.0 0.5",
                                   "fix 2 g1 spring couple g2 3.0 4.0 4.0 4.0 0.0"], ids=["tether", "couple"])
def test_spring_energy_and_force_equal_lammps(tmp_path, fixes):
    ref, ours, lmp, sim = _rows_both(tmp_path, LIQUID.format(fixes=fixes).replace("run 100", "run 30"))
    assert ours == ref
    fix = next(f for f in sim.fixes if f.id == "2")
    assert fix.compute_scalar() > 1e-3
    np.testing.assert_allclose(fix.compute_scalar(), lmp.extract_fix("2", 0, 0), rtol=1e-10, atol=1e-13)
    for i in range(4):
        np.testing.assert_allclose(fix.compute_vector(i), lmp.extract_fix("2", 0, 1, i), rtol=1e-10, atol=1e-13)


def test_spring_self_energy_and_thermostat_energies_equal_lammps(tmp_path):
    text = LIQUID.format(fixes="fix 2 g1 spring/self 2.0 xz\nfix 3 all temp/csvr 1.0 1.0 0.2 55\n"
                               "fix 4 g2 temp/berendsen 0.7 0.7 0.3").replace("run 100", "run 40")
    ref, ours, lmp, sim = _rows_both(tmp_path, text)
    assert ours == ref
    fixes = {f.id: f for f in sim.fixes}
    for fid in ("2", "3", "4"):
        value = fixes[fid].compute_scalar()
        assert abs(value) > 1e-4
        np.testing.assert_allclose(value, lmp.extract_fix(fid, 0, 0), rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("name", ["poiseuille_2d", "temp_berendsen", "temp_csvr", "wall_slab", "spring_tether"])
def test_inputs_first_100_rows_equal_lammps(tmp_path, name):
    text = open(os.path.join(INPUTS, f"in.{name}")).read()
    ref, ours, _, _ = _rows_both(tmp_path, text)
    assert len(ref) == 102  # header + steps 0..500 every 5
    assert ours == ref


def test_csvr_econserve_is_flat_and_berendsen_tallies_its_heat(tmp_path):
    """ecouple carries what the thermostats exchange: econserve drifts far less than etotal."""
    for name in ("temp_berendsen", "temp_csvr"):
        sim = mdgpu_run(tmp_path, open(os.path.join(INPUTS, f"in.{name}")).read())
        et, ec = sim.thermo["TotEng"], sim.thermo["Econserve"]
        assert np.ptp(et) > 0.1  # per atom (thermo norm yes): the bath exchanges energy
        assert np.ptp(ec) < 0.1 * np.ptp(et)


REFUSALS = [
    ("fix 2 all temp/berendsen 1.0 1.0 0.0", "Fix temp/berendsen Tdamp must be > 0.0"),
    ("fix 2 all temp/berendsen 1.0 1.0", "missing arguments (usage: fix ID GROUP temp/berendsen Tstart Tstop Tdamp)"),
    ("fix 2 all temp/berendsen v_t 1.0 0.1",
     "fix temp/berendsen with a variable temperature (v_t) is not supported by mdgpu"),
    ("fix 2 all temp/csvr 1.0 1.0 0.1 0", "Illegal fix temp/csvr random seed: must be a positive integer"),
    ("fix 2 all temp/csvr 1.0 1.0 -1.0 5", "Fix temp/csvr Tdamp must be > 0.0"),
    ("fix 2 all temp/csvr 1.0 1.0 0.1 5 7", "too many arguments (usage: fix ID GROUP temp/csvr Tstart Tstop Tdamp seed)"),
    ("fix 2 all viscous 0.1 scale 1", "missing values for keyword scale (usage: fix ID GROUP viscous gamma [scale type ratio])"),
    ("fix 2 all viscous 0.1 scale 1 2.0 ratio", "unknown keyword ratio (usage: fix ID GROUP viscous gamma [scale type ratio])"),
    ("fix 2 all gravity 1.0 down 1", "unknown gravity style down (usage: fix ID GROUP gravity magnitude chute|spherical|vector args)"),
    ("fix 2 all gravity 1.0 vector 1 0",
     "fix gravity vector takes 3 value(s) (usage: fix ID GROUP gravity magnitude chute|spherical|vector args)"),
    ("fix 2 all gravity v_g vector 1 0 0", "fix gravity with a variable (v_g) is not supported by mdgpu"),
    ("fix 2 g1 spring tether 1.0 0 0 0 -1.0", "R0 < 0 for fix spring command"),
    ("fix 2 g1 spring couple g1 1.0 0 0 0 0.0", "Two groups cannot be the same in fix spring couple"),
    ("fix 2 g1 spring couple nope 1.0 0 0 0 0.0", "Could not find fix spring couple group ID nope"),
    ("fix 2 g1 spring/self 1.0 xx", "Illegal fix spring/self dimension xx (usage: fix ID GROUP spring/self K [xyz|xy|xz|yz|x|y|z])"),
    ("fix 2 all recenter 0 0 0 units metal",
     "expected box, lattice or fraction for units (usage: fix ID GROUP recenter x y z [shift group] [units box|lattice|fraction])"),
    ("fix 2 all wall/lj93 zlo EDGE 1.0 1.0 2.5", "Cannot use fix wall in periodic dimension"),
]

WALL_REFUSALS = [
    ("fix 2 all wall/lj93 zlo EDGE 1.0 1.0 2.5 zlo 1.0 1.0 1.0 2.5", "Wall defined twice in fix wall command"),
    ("fix 2 all wall/lj126 zlo EDGE 1.0 1.0 0.0", "Fix wall cutoff <= 0.0"),
    ("fix 2 all wall/lj93 xlo EDGE 1.0 1.0 2.5", "Cannot use fix wall in periodic dimension"),
    ("fix 2 all wall/lj93 zlo EDGE 1.0 1.0", "missing values for wall zlo (usage: fix ID GROUP wall/lj93 face coord "
                                            "epsilon sigma cutoff ... [units lattice|box] [pbc yes|no])"),
    ("fix 2 all wall/harmonic zlo v_z 1.0 1.0 2.5", "fix wall/harmonic with a variable (v_z) is not supported by mdgpu"),
    ("fix 2 all wall/lj93 zlo EDGE 1.0 1.0 2.5 fld yes", "fix wall/lj93 keyword fld yes is not supported by mdgpu"),
]


def _refusal(tmp_cwd, template, line, message):
    text = template.format(fixes=line).replace("run 100", "")
    path = write(tmp_cwd, text)
    lineno = text.splitlines().index(line) + 1
    assert script_error(path) == f"{path}:{lineno}: fix: {message}"


@pytest.mark.parametrize("line, message", REFUSALS, ids=[m for _, m in REFUSALS])
def test_refusals_are_one_line(tmp_cwd, line, message):
    _refusal(tmp_cwd, LIQUID, line, message)


@pytest.mark.parametrize("line, message", WALL_REFUSALS, ids=[m for _, m in WALL_REFUSALS])
def test_wall_refusals_are_one_line(tmp_cwd, line, message):
    _refusal(tmp_cwd, SLAB, line, message)


def test_wall_in_2d_z_and_atom_behind_wall_are_refused(tmp_path):
    text = open(os.path.join(INPUTS, "in.poiseuille_2d")).read()
    path = write(tmp_path, text.replace("fix 5 all wall/lj93 ylo EDGE", "fix 5 all wall/lj93 zlo EDGE"))
    assert script_error(path).endswith("fix: Cannot use fix wall zlo/zhi for a 2d simulation")
    # a wall inside the slab: atoms behind it at the set-up force (LAMMPS's error, at run)
    behind = SLAB.format(fixes="fix 2 all wall/lj93 zlo 2.0 1.0 1.0 2.5")
    lmp_err = None
    try:
        lammps_run(behind)
    except Exception as exc:  # LAMMPS raises on its error
        lmp_err = str(exc)
    assert lmp_err is not None and "Particle on or inside fix wall surface" in lmp_err
    path = write(tmp_path, behind)
    assert script_error(path).endswith("Particle on or inside fix wall surface")


def test_reference_backend_equals_cpu(tmp_path):
    """The reference backend (numpy primitives, scalar programs interpreted) against cpu."""
    text = SLAB.format(fixes="fix 2 all wall/lj93 zlo EDGE 1.0 1.0 2.5 zhi EDGE 1.5 1.0 1.2\n"
                             "fix 3 all temp/csvr 1.5 1.5 0.2 99\nfix 4 all gravity 0.5 vector 0 0 -1\n"
                             "fix 5 all viscous 0.1\ngroup g type 2\nfix 6 g spring tether 2.0 NULL 3.0 NULL 0.0\n"
                             "fix 7 all spring/self 0.2 xy\nfix 8 all recenter INIT NULL NULL")
    text = text.replace("block 0 4 0 4 0 5", "block 0 3 0 3 0 5").replace("run 100", "run 20")
    text = text.replace("thermo 10", "thermo 5")
    runs = [mdgpu_run(tmp_path, text, backend=b) for b in ("reference", "cpu")]
    for key in ("Temp", "TotEng", "Press", "Pzz"):
        np.testing.assert_allclose(runs[0].thermo[key], runs[1].thermo[key], rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(runs[0].positions, runs[1].positions, rtol=0, atol=1e-10)


