"""fix msst against LAMMPS (the lammps module, same process): the printed thermo rows of a
shocked 256-atom fcc LJ crystal (metal units), with f_ID and f_ID[1..4], vol, press, temp,
Lz, ecouple and econserve, for the shock along z and x, with and without artificial viscosity
(the Taylor branch of the volume update at mu = 0), with given p0 / v0 / e0, with tscale 0,
on a group, over two runs; the refusals as one-line errors."""
import pytest

from conftest import lammps_run, mdgpu_run, script_error, write
from test_lammps_agreement import _thermo_rows

import mdgpu

CRYSTAL = """
units metal
boundary p p p
atom_style atomic
lattice fcc 5.3589
region box block 0 4 0 4 0 4
create_box 1 box
create_atoms 1 box
mass 1 40.0
velocity all create 600.0 9999
pair_style lj/cut 8.5
pair_coeff 1 1 0.01032 3.405
timestep 2e-3
{pre}
fix s {group} msst {args}
thermo_style custom step temp pe etotal vol press pxx pzz lx lz f_s f_s[1] f_s[2] f_s[3] f_s[4] ecouple econserve
thermo 10
run {steps}
{post}
"""


def _rows_both(tmp_path, text):
    lmp_log = str(tmp_path / "log.lammps")
    lammps_run(text, log=lmp_log).close()
    ours = tmp_path / "log.mdgpu"
    mdgpu_run(tmp_path, text, log=str(ours)).close()
    return _thermo_rows(open(lmp_log).read()), _thermo_rows(ours.read_text())


CASES = {
    "z-viscous": dict(args="z 28.0 q 200 mu 3e2 tscale 0.01"),
    # mu 0: B = 0, the volume rate takes the Taylor branch; D small only through omega^2
    "x-inviscid": dict(args="x 40.0 q 50 tscale 0.05"),
    "given-references": dict(args="y 30.0 q 100 mu 10 p0 100.0 v0 9900.0 e0 -2.0 tscale 0.0"),
    "group-two-runs": dict(pre="region half block INF INF INF INF INF 2\ngroup half region half",
                           group="half", args="z 25.0 q 300 mu 100", steps=50, post="run 40"),
}


@pytest.mark.parametrize("case", list(CASES.values()), ids=list(CASES))
def test_msst_rows_equal_lammps(tmp_path, case):
    text = CRYSTAL.format(pre=case.get("pre", ""), group=case.get("group", "all"), args=case["args"],
                          steps=case.get("steps", 100), post=case.get("post", ""))
    ref, ours = _rows_both(tmp_path, text)
    assert len(ref) == (12 if "post" not in case else 7 + 6)
    assert ours == ref


def test_msst_compresses_along_the_shock_only(tmp_path):
    """The shock along z shortens Lz; Lx and Ly stay; the Lagrangian position moves back."""
    text = CRYSTAL.format(pre="", group="all", args="z 28.0 q 200 mu 3e2 tscale 0.01", steps=60, post="")
    sim = mdgpu_run(tmp_path, text)
    lo, hi = sim.state.box.lo, sim.state.box.hi
    assert hi[0] - lo[0] == pytest.approx(4 * 5.3589, abs=1e-12)
    assert hi[1] - lo[1] == pytest.approx(4 * 5.3589, abs=1e-12)
    assert hi[2] - lo[2] < 4 * 5.3589 - 0.05
    fix = next(f for f in sim.fixes if f.id == "s")
    assert fix.compute_vector(3) < 0.0
    assert fix.compute_vector(2) > 0.0


REFUSALS = {
    "fix s all msst": "Illegal fix msst command",
    "fix s all msst z": "Expected floating point parameter instead of NULL or empty string in input script or data file",
    "fix s all msst w 10.0": "Illegal fix msst command",
    "fix s all msst z -1.0": "Illegal fix msst command",
    "fix s all msst z 10.0 q": "Illegal fix msst command",
    "fix s all msst z 10.0 bogus 1": "Illegal fix msst command",
    "fix s all msst z 10.0 tscale 1.5": "Fix msst tscale must satisfy 0 <= tscale < 1",
    "fix s all msst z 10.0 beta 2": "Illegal fix msst command",
    "fix s all msst z 10.0 dftb maybe": "Expected boolean parameter instead of 'maybe' in input script or data file",
    "fix s all msst z 10.0\nfix_modify s energy yes": "Fix s msst does not support fix_modify energy command",
}

BASE = """
units metal
boundary p p {zb}
lattice fcc 5.3589
region box block 0 2 0 2 0 2
create_box 1 box
create_atoms 1 box
mass 1 40.0
pair_style lj/cut 8.5
pair_coeff 1 1 0.01032 3.405
"""


def _lammps_error(text):
    lmp = mdgpu.lammps_engine.new_lammps()
    with pytest.raises(Exception) as err:
        lmp.commands_string(text)
    return str(err.value)


@pytest.mark.parametrize("line", list(REFUSALS), ids=range(len(REFUSALS)))
def test_msst_refusals_as_lammps(tmp_path, line):
    text = BASE.format(zb="p") + line + "\n"
    assert REFUSALS[line] in _lammps_error(text)
    assert script_error(write(tmp_path, text)).endswith(REFUSALS[line])


def test_msst_nonperiodic_box_refused_as_lammps(tmp_path):
    text = BASE.format(zb="f") + "fix s all msst z 10.0\n"
    assert "Fix msst requires a periodic box" in _lammps_error(text)
    assert script_error(write(tmp_path, text)).endswith("Fix msst requires a periodic box")


@pytest.mark.parametrize("line", ["fix s all msst z 10.0 dftb yes",
                                  "compute t all temp\nfix s all msst z 10.0\nfix_modify s temp t",
                                  "compute t all temp\ncompute p all pressure t\nfix s all msst z 10.0\n"
                                  "fix_modify s press p"], ids=["dftb", "temp", "press"])
def test_msst_not_supported_one_line(tmp_path, line):
    """What LAMMPS accepts and mdgpu does not model: DFTB+ coupling, other computes."""
    text = BASE.format(zb="p") + line + "\n"
    lammps_run(text).close()  # LAMMPS takes these lines
    msg = script_error(write(tmp_path, text))
    assert "\n" not in msg and msg.endswith("is not supported by mdgpu")


def test_msst_reference_backend_rows_equal_lammps(tmp_path):
    """The test oracle (numpy reference backend) on a 32-atom cell gives LAMMPS's rows too."""
    text = CRYSTAL.format(pre="", group="all", args="z 28.0 q 20 mu 30 tscale 0.02", steps=20, post="")
    text = text.replace("0 4 0 4 0 4", "0 2 0 2 0 2").replace("lj/cut 8.5", "lj/cut 5.0") \
        .replace("thermo 10", "thermo 5")
    lmp_log = str(tmp_path / "log.lammps")
    lammps_run(text, log=lmp_log).close()
    ours = tmp_path / "log.mdgpu"
    mdgpu_run(tmp_path, text, backend="reference", log=str(ours)).close()
    ref = _thermo_rows(open(lmp_log).read())
    assert len(ref) == 6
    assert _thermo_rows(ours.read_text()) == ref


LJ_UNITS = """
units lj
lattice fcc 1.0
region box block 0 4 0 4 0 4
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 0.5 4928459
pair_style lj/cut 2.5
pair_modify tail yes
pair_coeff 1 1 1.0 1.0 2.5
timestep 0.003
fix s all msst x 6.0 q 5 mu 0.5 tscale 0.05
thermo_style custom step temp pe etotal vol press pxx lx f_s f_s[1] f_s[2] f_s[3] f_s[4] ecouple econserve
thermo 10
run 60
"""


def test_msst_lj_units_norm_and_tail_equal_lammps(tmp_path):
    """lj units: thermo normalises the extensive f_ID and ecouple by N (f_ID[1..4] are
    intensive); the tail correction enters the fix's pressure and pe."""
    ref, ours = _rows_both(tmp_path, LJ_UNITS)
    assert len(ref) == 8
    assert ours == ref
