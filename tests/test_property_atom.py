"""fix property/atom values (set, atom-style variables, compute property/atom, dump custom)
equal LAMMPS's, follow atoms through sorts and deletions, and LAMMPS's refusals."""
import pytest

from conftest import lammps_run, mdgpu_run, script_error, write
from test_lammps_agreement import _thermo_rows

BASE = """
units lj
atom_style atomic
lattice fcc 0.8442
region box block 0 3 0 3 0 3
create_box 2 box
create_atoms 1 box
mass * 1.0
velocity all create 1.5 87287
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0 2.5
"""

RUN = BASE + """
fix p all property/atom d_w i_flag d2_arr 2 ghost yes
variable idv atom id*0.1
set group all d_w 0.5
set atom 5*20 i_flag 3
set atom 1*50 d2_arr[2] v_idv
compute p all property/atom d_w i_flag d2_arr[2]
variable s atom d_w*2+i_flag*x
compute r all reduce sum c_p[1] c_p[2] c_p[3] v_s
fix 1 all nve
thermo_style custom step temp pe c_r[1] c_r[2] c_r[3] c_r[4]
thermo 10
dump 1 all custom 10 DUMP id i_flag d_w d2_arr[2]
dump_modify 1 sort id
run 20
region cut block 0 1 INF INF INF INF
delete_atoms region cut
run 20
"""


def test_values_rows_and_dump_equal_lammps(tmp_path):
    lmp_log, ours = str(tmp_path / "lmp.log"), tmp_path / "ours.log"
    lammps_run(RUN.replace("DUMP", str(tmp_path / "lmp.dump")), log=lmp_log).close()
    mdgpu_run(tmp_path, RUN.replace("DUMP", str(tmp_path / "our.dump")), log=str(ours))
    ref = _thermo_rows(open(lmp_log).read())
    assert len(ref) == 8
    assert _thermo_rows(ours.read_text()) == ref
    assert (tmp_path / "our.dump").read_text() == (tmp_path / "lmp.dump").read_text()


@pytest.mark.parametrize("post, message", [
    ("fix p all property/atom", "Illegal fix property/atom command"),
    ("fix p all property/atom d_a d_a", "Fix property/atom vector name already exists"),
    ("fix p all property/atom i_a\nfix q all property/atom d_a", "Fix property/atom vector name already exists"),
    ("fix p all property/atom foo", "Illegal fix property/atom command"),
    ("fix p all property/atom d2_a 0", "Invalid array columns number 0 in fix property/atom"),
    ("fix p all property/atom d_a ghost maybe",
     "Expected boolean parameter instead of 'maybe' in input script or data file"),
    ("fix p all property/atom d_a\nset atom 1 d_b 2.0", "Set keyword or custom property b does not exist"),
    ("fix p all property/atom i_a\nset atom 1 i_a 2.5",
     "Expected integer parameter instead of '2.5' in input script or data file"),
    ("fix p all property/atom d_a\nset atom 1 i_a 2", "Set command custom property a is not integer"),
    ("fix p all property/atom d2_a 2\nset atom 1 d2_a[3] 1.0",
     "Set command per-atom custom double array a is accessed out-of-range"),
    ("fix p all property/atom d2_a 2\nset atom 1 d2_a 1.0", "Set command custom double property a is not a vector"),
    ("compute p all property/atom d_b", "Compute property/atom property b does not exist"),
    ("fix p all property/atom i2_a 2\ncompute p all property/atom i2_a",
     "Compute property/atom custom array a is not indexed"),
    ("fix p all property/atom d_a\ndump 1 all custom 1 d.txt id d_b", "Could not find custom per-atom property ID: b"),
    ("fix p all property/atom d_a\nvariable v equal d_a[1]\nprint ${v}",
     "Referenced custom atom property in variable formula without atom map"),
    ("fix p all property/atom d_a\nvariable v equal d_a\nprint ${v}", "Variable v: Invalid syntax in variable formula"),
])
def test_refusals_are_lammps_messages(tmp_path, tmp_cwd, post, message):
    text = BASE + post + "\n"
    assert script_error(write(tmp_path, text)).endswith(message)
    with pytest.raises(Exception) as err:
        lammps_run(text).close()
    assert message in str(err.value)


def test_physical_properties_not_supported(tmp_path):
    assert script_error(write(tmp_path, BASE + "fix p all property/atom rmass\n")).endswith(
        "fix property/atom rmass is not supported by mdgpu")
