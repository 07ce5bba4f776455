"""run N every M "cmd" ...: chunked runs with commands between them, thermo rows digit for
digit as LAMMPS (fix nvt's ramp restarts each chunk unless start/stop are given)."""
import mdgpu
from conftest import lammps_run, write
from test_thermostats_groups import thermo_rows

TEXT = """
units lj
lattice fcc 0.8442
region b block 0 4 0 4 0 4
create_box 1 b
create_atoms 1 box
mass * 1
pair_style lj/cut 2.5
pair_coeff * * 1 1
velocity all create 1.5 87287 loop geom
fix 1 all nvt temp 1.5 0.8 0.5
thermo 10
variable t equal temp
run 60 every 25 "velocity all scale 1.2" "print 'T = $t'"
run 30 start 0 stop 200 every 10 NULL
run 100 upto every 20 "fix 1 all nvt temp 1.0 1.0 0.5"
run 0 every 5 "print hello"
"""


def test_run_every_rows_and_commands_match_lammps(tmp_path):
    lammps_run(TEXT, log=str(tmp_path / "log.lammps")).close()
    mdgpu.Simulation.from_lammps(write(tmp_path, TEXT), backend="reference", log=str(tmp_path / "log.mdgpu")).close()
    ref, ours = (open(tmp_path / n).read() for n in ("log.lammps", "log.mdgpu"))
    assert len(thermo_rows(ref)) == 27
    assert thermo_rows(ours) == thermo_rows(ref)
    printed = [[ln for ln in t.splitlines() if ln.startswith(("T =", "hello"))] for t in (ref, ours)]
    assert printed[0] == printed[1] == ["T = 1.2"] * 3 + ["hello"]


def test_run_every_command_errors_are_located_at_the_run_line(tmp_path):
    path = write(tmp_path, TEXT.split("velocity all create")[0] + "fix 1 all nve\nrun 10 every 5 \"bogus 1\"\n")
    try:
        mdgpu.Simulation.from_lammps(path, backend="reference")
    except mdgpu.MdgpuError as exc:
        assert str(exc) == f"{path}:11: bogus: unknown command bogus"
    else:
        raise AssertionError("no error")
