"""thermo_style one|multi|yaml|custom and thermo_modify line, format, colname, warn against
LAMMPS (the lammps module, same test): the printed thermo text of each run, character for
character (multi's wall-clock CPU masked), both log parsers (lammps.formats.LogFile and the
PyPI lammps-logfile) reading our log as they read LAMMPS's, sim.thermo's columns named as the
parsers name them, full-precision rows, and LAMMPS's refusals as one-line errors."""
import re

import numpy as np
import pytest

import mdgpu
from conftest import lammps_run, write

BOX = """
units lj
lattice fcc 0.8442
region box block 0 3 0 3 0 3
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.44 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
fix 1 all nve
thermo 5
"""

CASES = {
    "styles": """
thermo_style multi
run 10
thermo_style yaml
run 0
thermo_style one
run 5
thermo_style custom step temp pe etail ebond ecoul c_thermo_press[1] v_a
thermo_modify line multi
run 5
thermo_modify line yaml format float %12.6f
run 5
""",
    "volume": """
unfix 1
fix 1 all npt temp 1.44 1.44 0.5 iso 1.0 1.0 2.0
thermo_style one
run 10
thermo_style multi
run 5
thermo_style custom step temp press
run 5
""",
    "formats": """
thermo_style custom step temp pe press c_thermo_press[2] v_a atoms
thermo_modify format line "%6d %10.5f %11.4e %9.3f %g %8.2f %5d" format 3 %12.8f
run 10
thermo_modify format int %4d format pe %10.6f colname 1 Time-step colname press P
run 5
thermo_modify format -2 %6.1f colname -1 N colname temp T format float %10.3g
run 5
thermo_modify format none
run 5
thermo_modify colname default line multi format 2 %10.7f
run 5
""",
    "warn": """
group one id 1
compute t1 one temp
thermo_style custom step temp press
thermo_modify warn 2
thermo_modify temp t1
thermo_modify temp t1
thermo_modify temp t1
thermo_modify temp t1
run 0
thermo_modify temp t1
thermo_modify warn reset
thermo_modify temp t1
run 0
thermo_modify temp t1
thermo_modify warn default
thermo_modify temp t1
run 0
thermo_modify warn ignore
thermo_modify temp t1
thermo_modify warn always
thermo_modify temp t1
run 0
""",
}


def thermo_text(log_text):
    """Every run's printed thermo text (memory line to Loop time, the memory line left out,
    multi's CPU seconds masked) and the WARNING lines (LAMMPS's source location left out)."""
    out, inside = [], False
    for line in log_text.splitlines():
        if line.startswith("Per MPI rank memory"):
            inside = True
            continue
        if line.startswith("Loop time"):
            inside = False
        if line.startswith("WARNING"):
            out.append(re.sub(r" \(src/[^)]*\)$", "", line))
        elif inside:
            out.append(re.sub(r"CPU = +\S+ \(sec\)", "CPU = # (sec)", line))
    return out


def _both(tmp_path, body):
    text = BOX + "variable a equal 2*step\n" + body
    ref = tmp_path / "log.lammps"
    lammps_run(text, log=str(ref)).close()
    ours = tmp_path / "log.mdgpu"
    sim = mdgpu.Simulation.from_lammps(write(tmp_path, text), backend="cpu", log=str(ours))
    sim.close()
    return sim, ref, ours


@pytest.mark.parametrize("case", sorted(CASES))
def test_printed_thermo_equals_lammps(tmp_path, case):
    """Each run's printed thermo text equals LAMMPS's, character for character."""
    _, ref, ours = _both(tmp_path, CASES[case])
    want, got = thermo_text(ref.read_text()), thermo_text(ours.read_text())
    assert len(want) > 10
    assert got == want


@pytest.mark.parametrize("case", sorted(CASES))
def test_parsers_read_ours_as_lammps(tmp_path, case):
    """lammps.formats.LogFile and lammps-logfile read our log as they read LAMMPS's (the same
    runs, columns and values; multi's CPU left out); sim.thermo's columns of the last run are
    LogFile's."""
    from lammps.formats import LogFile
    lammps_logfile = pytest.importorskip("lammps_logfile")
    sim, ref, ours = _both(tmp_path, CASES[case])
    try:
        want = LogFile(str(ref)).runs
    except Exception as exc:  # LogFile cannot read LAMMPS's own log of this case either
        with pytest.raises(type(exc)):
            LogFile(str(ours))
        want = None
    if want is not None:
        got = LogFile(str(ours)).runs
        assert len(got) == len(want) and want
        for w, g in zip(want, got):
            assert list(g) == list(w)
            for col in w:
                if col != "CPU":
                    np.testing.assert_allclose(np.asarray(g[col], float), np.asarray(w[col], float),
                                               rtol=1e-6, atol=1e-6)
        assert list(sim.thermo_runs[-1]) == [c for c in want[-1] if c != "CPU"]
    try:
        theirs = lammps_logfile.File(str(ref))
    except Exception as exc:  # the parser cannot read LAMMPS's own log of this case either
        with pytest.raises(type(exc)):
            lammps_logfile.File(str(ours))
        return
    mine = lammps_logfile.File(str(ours))
    assert mine.get_keywords() == theirs.get_keywords()
    for col in theirs.get_keywords():
        a, b = np.asarray(mine.get(col)), np.asarray(theirs.get(col))
        assert a.shape == b.shape
        if b.size:
            np.testing.assert_allclose(a.astype(float), b.astype(float), rtol=1e-6, atol=1e-6)


def test_full_precision_rows(tmp_path):
    """thermo_modify format float %20.15g (and yaml's default %.15g): LAMMPS's layout (headers
    equal, every line as long) and 15 significant digits that agree with LAMMPS's to 1e-12
    (pair sums in another order differ in the 15th digit already at step 0)."""
    body = ("thermo_style custom step temp pe press etotal\nthermo_modify format float %20.15g\nrun 0\nrun 20\n"
            "thermo_style yaml\nrun 0\n")
    _, ref, ours = _both(tmp_path, body)
    want, got = thermo_text(ref.read_text()), thermo_text(ours.read_text())
    def shape(line):  # yaml rows are unpadded: their item count; padded rows: their length
        return ("yaml", line.count(",")) if line.startswith("  - [") else len(line)
    assert [shape(line) for line in got] == [shape(line) for line in want]
    assert [line for line in got if "Step" in line] == [line for line in want if "Step" in line]
    assert len(want[1].split()) == 5 and all(len(w) >= 16 for w in want[1].split()[2:])
    from lammps.formats import LogFile
    for w, g in zip(LogFile(str(ref)).runs, LogFile(str(ours)).runs):
        for col in w:
            np.testing.assert_allclose(g[col], w[col], rtol=1e-12, atol=1e-13)


def _lammps_error(text):
    lmp = mdgpu.lammps_engine.new_lammps()
    try:
        lmp.commands_string(text)
    except Exception as exc:
        return re.sub(r" \(src/[^)]*\)$", "", str(exc).splitlines()[0]).removeprefix("ERROR: ")
    finally:
        lmp.close()
    return None


@pytest.mark.parametrize("cmd", [
    "thermo_style bogus", "thermo_style custom", "thermo_modify", "thermo_modify line bogus",
    "thermo_modify line", "thermo_modify colname 99 X", "thermo_modify colname 0 X",
    "thermo_modify colname -4 X", "thermo_modify colname press X", "thermo_modify colname 1",
    "thermo_modify colname", "thermo_modify colname 1.5 X", "thermo_modify format 99 %g",
    "thermo_modify format int %g", "thermo_modify format float", "thermo_modify format",
    "thermo_modify format bogus %g", "thermo_modify bogus 1", "thermo_modify warn x",
    "thermo_modify warn", "thermo_modify every 5", "thermo_modify temp",
    "thermo_modify press thermo_press",
])
def test_refusals_are_lammps_one_liners(tmp_path, cmd):
    """Each misuse: LAMMPS's error text, as one line."""
    text = BOX + "thermo_style custom step temp pe\n" + cmd + "\nrun 0\n"
    want = _lammps_error(text)
    assert want
    with pytest.raises(mdgpu.MdgpuError) as err:
        mdgpu.Simulation.from_lammps(write(tmp_path, text), backend="cpu")
    msg = str(err.value)
    assert "\n" not in msg and msg.endswith(want), (msg, want)


def test_thermo_style_resets_thermo_modify(tmp_path):
    """A new thermo_style drops norm/format/colname (LAMMPS's new Thermo): rows of the new
    style print as LAMMPS's, after LAMMPS's warning."""
    body = ("thermo_style custom step pe\nthermo_modify norm no format float %8.3f colname pe E\nrun 0\n"
            "thermo_style custom step pe\nrun 0\n")
    _, ref, ours = _both(tmp_path, body)
    got = thermo_text(ours.read_text())
    assert got == thermo_text(ref.read_text())
    assert "WARNING: New thermo_style command, previous thermo_modify settings will be lost" in got
