"""Data files (read_data/write_data) and script flow (include, jump/label/next, log, clear)."""
import os

import numpy as np
import pytest

import mdgpu
from conftest import INPUTS, lammps_run, script_error, write

MAKE = """units lj
lattice fcc 0.8442
region box block 0 3 0 3 0 3
create_box 2 box
create_atoms 1 box basis 2 2
mass 1 1.0
mass 2 2.0
velocity all create 1.0 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0
pair_coeff 2 2 0.5 1.1 2.2
fix 1 all nve
run 30
write_data {path}
"""
READ = """units lj
pair_style lj/cut 2.5
read_data {path}
thermo_style custom step pe press pxx pyy pzz pxy pxz pyz etotal
fix 1 all nve
run 0
"""


def test_read_data_of_lammps_file_gives_lammps_step0(tmp_path):
    data = tmp_path / "lammps.data"
    lammps_run(MAKE.format(path=data)).close()
    lmp = lammps_run(READ.format(path=data))
    sim = mdgpu.Simulation.from_lammps(write(tmp_path, READ.format(path=data)), backend="cpu")
    for key, col in (("pe", "PotEng"), ("press", "Press"), ("pxx", "Pxx"), ("pyy", "Pyy"), ("pzz", "Pzz"),
                     ("pxy", "Pxy"), ("pxz", "Pxz"), ("pyz", "Pyz"), ("etotal", "TotEng")):
        assert sim.thermo[col][0] == pytest.approx(lmp.get_thermo(key), rel=1e-10), key


def test_round_trip_mdgpu_lammps_mdgpu_keeps_every_number(tmp_path):
    m1, l2 = tmp_path / "m1.data", tmp_path / "l2.data"
    s1 = mdgpu.Simulation.from_lammps(write(tmp_path, MAKE.format(path=m1), "in.make"), backend="cpu")
    lammps_run(f"units lj\npair_style lj/cut 2.5\nread_data {m1}\nwrite_data {l2}\n").close()
    s2 = mdgpu.Simulation.from_lammps(write(tmp_path, f"units lj\npair_style lj/cut 2.5\nread_data {l2}\n",
                                            "in.read"), backend="cpu")
    x1, im1 = s1.state.wrapped()
    o1, o2 = np.argsort(s1.state.ids), np.argsort(s2.state.ids)
    assert np.abs(im1).max() > 0  # the test is only meaningful with some non-zero image flags
    np.testing.assert_array_equal(x1[o1], s2.state.x[o2])
    np.testing.assert_array_equal(im1[o1], s2.state.image[o2])
    np.testing.assert_array_equal(s1.state.v[o1], s2.state.v[o2])
    np.testing.assert_array_equal(s1.state.types[o1], s2.state.types[o2])
    # mdgpu's own file keeps the per-pair cutoff (LAMMPS's "Pair Coeffs" form drops it).
    s3 = mdgpu.Simulation.from_lammps(write(tmp_path, f"units lj\npair_style lj/cut 2.5\nread_data {m1}\n",
                                            "in.read_own"), backend="cpu")
    assert s3.pair.cut[2, 2] == 2.2 and s3.pair.sigma[2, 2] == 1.1 and s3.pair.epsilon[2, 2] == 0.5


def rows(text, marks=("===",)):
    out, on = [], False
    for line in text.splitlines():
        if line.startswith(marks):
            out.append(line)
        elif line.lstrip().startswith("Step"):
            on = True
            out.append(line)
        elif line.startswith("Loop time"):
            on = False
        elif on:
            out.append(line)
    return out


@pytest.mark.parametrize("name", ["in.temperature_loop", "in.wall"])
def test_scripts_log_like_lammps(tmp_path, name):
    variables = {"steps": 100}
    text = "variable steps index 100\n" + open(os.path.join(INPUTS, name)).read()
    lammps_run(text, log=str(tmp_path / "log.lammps")).close()
    mdgpu.Simulation.from_lammps(os.path.join(INPUTS, name), variables=variables, backend="cpu",
                                 log=str(tmp_path / "log.mdgpu")).close()
    ref = rows(open(tmp_path / "log.lammps").read())
    ours = rows(open(tmp_path / "log.mdgpu").read())
    assert len(ref) >= 3 and ours == ref
    if name == "in.temperature_loop":
        assert [r for r in ours if r.startswith("===")] == ["=== T = 0.8 ===", "=== T = 1.0 ===", "=== T = 1.2 ==="]


def test_include_log_loop_variable_quit(tmp_cwd):
    (tmp_cwd / "setup.inc").write_text("units lj\nlattice fcc 0.8442\nregion box block 0 3 0 3 0 3\n"
                                       "create_box 1 box\ncreate_atoms 1 box\nmass 1 1.0\n"
                                       "pair_style lj/cut 2.5\npair_coeff 1 1 1.0 1.0\nfix 1 all nve\n")
    script = write(tmp_cwd, """
include setup.inc
variable i loop 3 pad
label again
log log.part${i}
print "pass ${i}"
run 5
next i
jump SELF again
log log.part1 append
print "after the loop"
variable gone string x
variable gone delete
quit
print "never"
""")
    sim = mdgpu.Simulation.from_lammps(script, backend="cpu")
    sim.close()
    assert sim.step == 15 and len(sim.thermo_runs) == 3
    assert "pass 2" in open("log.part2").read() and "pass 3" in open("log.part3").read()
    part1 = open("log.part1").read()
    assert "pass 1" in part1 and "after the loop" in part1 and "never" not in part1
    assert "gone" not in sim.variables.vars


FLOW_ERRORS = [
    ("include nope.inc\n", "include", "cannot open input script nope.inc: No such file or directory"),
    ("jump SELF nowhere\n", "jump", "label nowhere not found in {path}"),
    ("next undefined\n", "next", "invalid variable undefined in next command"),
    ("variable s string a\nnext s\n", "next", "invalid variable style string with next command (index or loop only)"),
    ("log\n", "log", "usage: log FILE|none [append]"),
    ("clear now\n", "clear", "clear takes no arguments"),
    ("read_data nope.data\n", "read_data", "cannot open data file nope.data: No such file or directory"),
    ("units lj\nregion b block 0 2 0 2 0 2 units box\ncreate_box 1 b\nread_data x.data\n", "read_data",
     "read_data into an existing box (add/offset/shift) is not supported by mdgpu"),
    ("variable l loop 3 1\n", "variable", "invalid variable loop range 3 1"),
]


@pytest.mark.parametrize("text,cmd,reason", FLOW_ERRORS)
def test_flow_and_data_errors(tmp_cwd, text, cmd, reason):
    path = write(tmp_cwd, text)
    assert script_error(path) == f"{path}:{text.count(chr(10))}: {cmd}: {reason.format(path=path)}"


def test_bad_data_files(tmp_cwd):
    head = "title\n\n2 atoms\n1 atom types\n\n0 2 xlo xhi\n0 2 ylo yhi\n0 2 zlo zhi\n\n"
    cases = {
        "bonds": (head.replace("1 atom types", "1 atom types\n1 bonds"), "data.bad:5: 'bonds' is not supported by mdgpu (atomic style only)"),
        "style": (head + "Atoms # full\n\n1 1 1 0 0 0 0\n2 1 1 0 1 1 1\n", "data.bad:10: atom style full is not supported by mdgpu (only atomic)"),
        "short": (head + "Atoms\n\n1 1 0.5 0.5 0.5\n", "data.bad: section Atoms ends after 1 of 2 lines"),
        "type": (head + "Atoms\n\n1 1 0.5 0.5 0.5\n2 3 1 1 1\n", "data.bad:13: atom type 3 is out of range 1-1"),
        "nan": (head + "Atoms\n\n1 1 0.5 nan 0.5\n2 1 1 1 1\n", "data.bad:12: Expected floating point parameter instead of 'nan' in input script or data file"),
    }
    for name, (data, message) in cases.items():
        (tmp_cwd / "data.bad").write_text(data)
        path = write(tmp_cwd, "units lj\nread_data data.bad\n")
        assert script_error(path) == f"{path}:2: read_data: {message}", name
