"""fix indent, press/berendsen, halt and the timer timeout against LAMMPS (the lammps module, in
the same test): the printed thermo rows of inputs/in.indent, in.indent_3d, in.press_berendsen
and in.press_berendsen_aniso; the step a fix halt stops at and what later runs do; the refusals
as LAMMPS's one-line errors. The cuda backend runs under the CUDA simulator in
cuda_sim_dynmore.py (run by test_cuda_simulator.py)."""
import os
import re

import pytest

import mdgpu

from conftest import INPUTS, lammps_run, mdgpu_run, script_error, write
from test_lammps_agreement import _thermo_rows


def _rows_both(tmp_path, text):
    lmp_log = str(tmp_path / "log.lammps")
    lammps_run(text, log=lmp_log).close()
    ours = tmp_path / "log.mdgpu"
    mdgpu_run(tmp_path, text, log=str(ours)).close()
    return _thermo_rows(open(lmp_log).read()), _thermo_rows(ours.read_text()), ours.read_text()


@pytest.mark.parametrize("name", ["in.indent", "in.indent_3d", "in.press_berendsen", "in.press_berendsen_aniso",
                                  "in.wall_region", "in.wall_region_block"])
def test_first_100_rows_equal_lammps(tmp_path, name):
    text = open(os.path.join(INPUTS, name)).read()
    ref, ours, _ = _rows_both(tmp_path, text)
    assert len(ref) >= 101  # header + 100 rows at least
    assert ours[:101] == ref[:101]


def test_indent_touches_the_slab(tmp_path):
    """The indenter input is not vacuous: its energy and force are non-zero by the end."""
    text = open(os.path.join(INPUTS, "in.indent")).read()
    sim = mdgpu_run(tmp_path, text, log=str(tmp_path / "log"))
    assert sim.thermo["f_4"][-1] > 0.1 and sim.thermo["f_4[2]"][-1] > 1.0


HALT = """
units lj
lattice fcc 0.8442
region box block 0 4 0 4 0 4
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 3.0 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
fix 1 all nve
variable t equal temp
{halt}
thermo 10
run 200
run 20
"""
MET = re.compile(r"Fix halt condition for fix-id 2 met on step (\d+) with value (\S+)")


@pytest.mark.parametrize("flags", ["", "error continue", "message no"])
def test_halt_stops_where_lammps_does(tmp_path, flags):
    text = HALT.format(halt=f"fix 2 all halt 3 v_t < 1.7 {flags}")
    lmp_log = str(tmp_path / "log.lammps")
    lmp = lammps_run(text, log=lmp_log)
    lmp_step = lmp.get_thermo("step")
    lmp.close()
    ours = tmp_path / "log.mdgpu"
    sim = mdgpu_run(tmp_path, text, log=str(ours))
    theirs, mine = open(lmp_log).read(), ours.read_text()
    assert sim.step == lmp_step
    a, b = MET.findall(theirs), MET.findall(mine)
    assert [s for s, _ in a] == [s for s, _ in b] == ([] if flags == "message no" else
                                                    ["15", "18"] if flags else ["15"])
    for (_, x), (_, y) in zip(a, b):
        assert float(y) == pytest.approx(float(x), rel=1e-12)
    loops = re.compile(r"Loop time of \S+ on \d+ procs for (\d+) steps")
    assert loops.findall(mine) == loops.findall(theirs)
    # the rows (the halt value's last digits follow the temperature's summation order)
    def rows(log):
        return [r for r in _thermo_rows(log) if not r.startswith("Fix halt")]
    assert rows(mine) == rows(theirs)


def test_halt_error_hard_is_lammps_message(tmp_path):
    path = write(tmp_path, HALT.format(halt="fix 2 all halt 3 v_t < 1.7 error hard"))
    msg = script_error(path)
    assert MET.search(msg).group(1) == "15"
    assert float(MET.search(msg).group(2)) == pytest.approx(1.4906985857069832, rel=1e-12)  # LAMMPS's value


def test_timer_timeout_zero_skips_runs(tmp_path):
    text = HALT.format(halt="timer timeout 0 every 5")
    lmp_log = str(tmp_path / "log.lammps")
    lammps_run(text, log=lmp_log).close()
    ours = tmp_path / "log.mdgpu"
    sim = mdgpu_run(tmp_path, text, log=str(ours))
    assert sim.step == 0
    assert "Loop time" not in open(lmp_log).read() and "Loop time" not in ours.read_text()
    line = "New timer settings: style=normal  mode=nosync  timeout=00:00:00"
    assert line in open(lmp_log).read() and line in ours.read_text()


def test_timer_timeout_tiny_stops_at_first_check(tmp_path):
    """A limit already past stops the run at its first check (every 7), with LAMMPS's warning."""
    text = HALT.format(halt="timer timeout 0.000001 every 7")
    lmp_log = str(tmp_path / "log.lammps")
    lmp = lammps_run(text, log=lmp_log)
    lmp_step = lmp.get_thermo("step")
    lmp.close()
    ours = tmp_path / "log.mdgpu"
    sim = mdgpu_run(tmp_path, text, log=str(ours))
    assert sim.step == lmp_step == 7
    assert "WARNING: Wall time limit reached" in ours.read_text()


BOX = """
units lj
{boundary}
lattice fcc 0.8442
region box block 0 3 0 3 0 3
create_box 1 box
create_atoms 1 box
mass 1 1.0
variable s string hello
variable t equal temp
region r sphere 2 2 2 2.0
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
fix 1 all nve
{fix}
run 0
"""


def test_wall_region_leak_is_lammps_error_at_the_same_step(tmp_path):
    """Soft harmonic walls let a hot atom through: LAMMPS's error, on the same step."""
    text = open(os.path.join(INPUTS, "in.wall_region_block")).read()
    text = text.replace("create 1.5", "create 3.0").replace("harmonic 50.0", "harmonic 5.0")
    lmp_log = str(tmp_path / "log.lammps")
    with pytest.raises(Exception):
        lammps_run(text, log=lmp_log)
    ours = tmp_path / "log.mdgpu"
    with pytest.raises(mdgpu.MdgpuError) as err:
        mdgpu_run(tmp_path, text, log=str(ours))
    assert str(err.value).endswith("Particle outside surface of region used in fix wall/region")
    def rows(log):  # the rows printed before the error
        return [r for r in _thermo_rows(log) if re.match(r"\s+\d", r)]
    theirs = rows(open(lmp_log).read())
    assert len(theirs) > 2 and rows(ours.read_text()) == theirs


@pytest.mark.parametrize("boundary,fix", [
    ("boundary p p f", "fix 2 all press/berendsen iso 1 1 1"),
    ("", "fix 2 all press/berendsen iso 1 1 -1"),
    ("", "fix 2 all press/berendsen x 1 1 1 y 1 2 1 couple xy"),
    ("", "fix 2 all press/berendsen iso 1 1 1 modulus 0"),
    ("", "fix 2 all press/berendsen iso 1 1 1 dilate some"),
    ("", "fix 2 all indent 10 sphere 1 1 1"),
    ("", "fix 2 all indent 10 plane q 1 lo"),
    ("", "fix 2 all indent 10 sphere 1 1 1 v_s"),
    ("", "fix 2 all indent 10 sphere 1 1 1 v_nope"),
    ("", "fix 2 all halt 0 v_t < 1"),
    ("", "fix 2 all halt 3 v_q < 1"),
    ("", "fix 2 all halt 3 foo < 1"),
    ("", "fix 2 all halt 3 v_t << 1"),
    ("", "fix 2 all halt 3 v_s < 1"),
    ("", "fix 2 all halt 3 v_t < 1 error bad"),
    ("", "fix 2 all halt 3 v_t < 1 bogus 1"),
    ("", "fix 2 all wall/region nope lj93 1 1 2.5"),
    ("", "fix 2 all wall/region r bogus 1 1 2.5"),
    ("", "fix 2 all wall/region r lj93 1 1 0"),
    ("", "fix 2 all wall/region r lj93 1 1"),
    ("", "fix 2 all wall/region r lj93 1 1 2.5 7"),
    ("", "fix 2 all wall/region r lj93 1 1 0.5"),
    ("", "timer bogus"),
    ("", "timer every -1"),
    ("", "timer timeout abc"),
])
def test_refusals_are_lammps_errors(tmp_path, boundary, fix):
    """The same one-line reason as LAMMPS's ERROR line (LAMMPS's text without its source tag)."""
    text = BOX.format(boundary=boundary, fix=fix)
    with pytest.raises(Exception) as err:
        lammps_run(text)
    lmp_msg = re.sub(r"\s*\(src/.*$", "", str(err.value).splitlines()[0]).replace("ERROR: ", "")
    lmp_msg = lmp_msg.split(": ", 1)[-1] if lmp_msg.startswith("ERROR on proc") else lmp_msg
    ours = script_error(write(tmp_path, text))
    assert ours.endswith(lmp_msg), (ours, lmp_msg)
