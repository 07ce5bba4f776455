"""processors, comm_style, comm_modify, balance and fix balance on one process: accepted and
checked as LAMMPS checks them, no effect on the dynamics, LAMMPS's one-process outputs
(balance statistics lines, fix balance scalar/vector in thermo) and xlat/ylat/zlat."""
import pytest

from conftest import lammps_run, mdgpu_run, script_error, write
from test_lammps_agreement import _thermo_rows

BASE = """
units lj
atom_style atomic
processors * 1 1 map xyz
lattice fcc 0.8442
region box block 0 4 0 4 0 4
create_box 2 box
create_atoms 1 box
mass * 1.0
region slab block 1 2 0 4 0 4
set region slab type 2
velocity all create 1.0 87287
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0 2.5
neighbor 0.3 bin
neigh_modify every 2 delay 4 check yes
group fast type 1
group slow type 2
"""

RUN = BASE + """
comm_modify cutoff 3.0 vel yes group all
fix p all property/atom d_WEIGHT
compute p all property/atom d_WEIGHT
balance 1.0 shift x 5 1.1 weight time 1.0
balance 1.0 x uniform
balance 1.0 shift xy 10 1.0 weight group 2 fast 0.8 slow 2.5 weight store WEIGHT
variable lastweight atom c_p
fix 0 all balance 10 0.9 shift x 10 1.0 weight var lastweight weight time 0.5 weight store WEIGHT
variable final equal f_0
compute s all reduce sum c_p
fix 1 all nve
thermo_style custom step temp pe press f_0 f_0[1] f_0[2] f_0[3] v_final c_s xlat ylat zlat
thermo 10
run 30
unfix 0
fix 0 all balance 0 1.0 shift x 5 1.0 weight neigh 1.0
run 20
"""

BAL_LINES = ("iteration count", "group weights", "time weight", "neighbor weight", "storing weight",
             "initial/final", "x cuts", "y cuts", "z cuts", "Neighbor list builds")


def _lines(text):
    return [ln for ln in text.splitlines() if ln.strip().startswith(BAL_LINES)]


def test_rows_and_balance_lines_equal_lammps(tmp_path):
    lmp_log, ours = str(tmp_path / "lmp.log"), tmp_path / "ours.log"
    lammps_run(RUN, log=lmp_log).close()
    mdgpu_run(tmp_path, RUN, log=str(ours))
    ref, got = open(lmp_log).read(), ours.read_text()
    assert len(_thermo_rows(ref)) == 9  # two headers, 4 + 3 rows
    assert _thermo_rows(got) == _thermo_rows(ref)
    assert _lines(got) == _lines(ref)


def test_rcb_with_tiled_in_2d_equals_lammps(tmp_path):
    text = """
    units lj
    dimension 2
    boundary p s p
    comm_style tiled
    lattice hex 0.85
    region box block 0 10 0 6 -0.5 0.5
    create_box 1 box
    create_atoms 1 box
    mass 1 1.0
    velocity all create 0.5 87287 loop geom
    pair_style lj/cut 2.5
    pair_coeff 1 1 1.0 1.0 2.5
    fix 1 all nve
    fix 10 all balance 5 0.9 rcb
    fix 2 all enforce2d
    thermo_style custom step temp epair press f_10[3] f_10 f_10[2]
    thermo 10
    run 40
    balance 1.0 rcb
    """
    lmp_log, ours = str(tmp_path / "lmp.log"), tmp_path / "ours.log"
    lammps_run(text, log=lmp_log).close()
    mdgpu_run(tmp_path, text, log=str(ours))
    ref, got = open(lmp_log).read(), ours.read_text()
    assert _thermo_rows(got) == _thermo_rows(ref)
    assert _lines(got) == _lines(ref)


@pytest.mark.parametrize("pre, post, message", [
    ("processors 2 1 1", "", "Specified processors != physical processors"),
    ("processors * 1", "", "Illegal processors command"),
    ("processors * 1 1 map foo", "", "Illegal processors command"),
    ("", "processors * 1 1", "Processors command after simulation box is defined"),
    ("", "comm_style foo", "Unknown comm_style argument: foo"),
    ("", "comm_modify cutoff -1", "Invalid cutoff -1 in comm_modify command"),
    ("", "comm_modify mode foo", "Unknown comm_modify mode argument: foo"),
    ("", "comm_modify group nope", "Invalid comm_modify keyword: group nope not found"),
    ("", "comm_modify cutoff/multi 1 1.0", "Use cutoff keyword to set cutoff in single mode"),
    ("", "comm_modify foo", "Unknown comm_modify keyword: foo"),
    ("", "balance 1.0", "Illegal balance command: missing argument(s)"),
    ("", "balance 1.0 rcb", "Balance rcb cannot be used with comm_style brick"),
    ("", "balance 1.0 shift xx 5 1.0", "Balance shift string xx is invalid"),
    ("", "balance 1.0 shift x 0 1.0", "Illegal balance shift value 0"),
    ("", "balance 1.0 shift x 5 0.9", "Illegal balance stop threshold value 0.9"),
    ("", "balance 1.0 shift x 5 1.0 weight foo", "Unknown (fix) balance weight method: foo"),
    ("", "balance 1.0 shift x 5 1.0 weight group 1 nope 2.0", "Unknown group in balance weight command: nope"),
    ("", "balance 1.0 shift x 5 1.0 weight var nope", "Variable name for balance weight does not exist"),
    ("", "balance 1.0 shift x 5 1.0 weight store nope", "Balance weight store vector does not exist"),
    ("", "balance 1.0 shift x 5 1.0 weight time 0", "Illegal balance weight command"),
    ("", "variable v atom 0\nbalance 1.0 shift x 5 1.0 weight var v", "Balance weight <= 0.0"),
    ("", "balance 1.0 shift x 5 1.0 foo", "Unknown (fix) balance keyword foo"),
    ("", "fix b all balance 10 1.0", "Illegal fix balance command: missing argument(s)"),
    ("", "fix b all balance 10 1.0 foo", "Unknown fix balance style foo"),
    ("", "fix b all balance -1 1.0 shift x 5 1.0", "Illegal fix balance nevery value -1"),
    ("", "fix b all balance 10 1.0 shift w 5 1.0", "Fix balance shift string w is invalid"),
    ("", "fix b all balance 10 1.0 shift x 0 1.0", "Illegal fix balance shift niter argument 0"),
    ("", "fix b all balance 10 1.0 rcb", "Fix balance rcb cannot be used with comm_style brick"),
    ("", "variable v atom 1.0\nfix b all balance 0 1.0 shift x 5 1.0 weight var v",
     "Fix balance nevery = 0 cannot be used with weight var"),
    ("", "variable v equal 1\nfix b all balance 10 1.0 shift x 5 1.0 weight var v",
     "Variable for balance weight has invalid style"),
])
def test_refusals_are_lammps_messages(tmp_path, pre, post, message):
    text = "units lj\n" + pre + "\n" + BASE.replace("units lj\n", "").replace("processors * 1 1 map xyz\n", "") + post + "\n"
    assert script_error(write(tmp_path, text)).endswith(message)
    lmp_text = text + "run 0\n"
    with pytest.raises(Exception, match=None) as err:
        lammps_run(lmp_text).close()
    assert message in str(err.value)
