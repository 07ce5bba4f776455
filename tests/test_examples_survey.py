"""validation/examples_survey.py on inputs of our own: shortening, log parsing, the first
ERROR and every blocker of an input, the table and the ranking. mdgpu only (no LAMMPS run):
the tool's LAMMPS side is its log parser, checked here on a LAMMPS-format log."""
from __future__ import annotations

import os

from validation import examples_survey as es

RUNS = """units lj
lattice fcc 0.8442
region box block 0 3 0 3 0 3
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.0 4928
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
fix 1 all nve
thermo 5
run 1000
"""

# two unknown commands (the second only seen once the first is commented out), then a thermo
# column that names the compute the survey had to comment out: it follows, not a blocker
STOPS = """units lj
lattice fcc 0.8442
region box block 0 3 0 3 0 3
create_box 1 box
create_atoms 1 box
mass 1 1.0
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
frobnicate all 3
compute hot all nosuchcompute/xyz
fix 1 all nve
thermo_style custom step temp c_hot
run ${n}
"""


def test_shorten_cuts_runs_and_minimize():
    text = "run 1000\nrun ${nprod}\nrun 500 upto\nminimize 1.0e-6 1.0e-8 1000 10000\nthermo 100\n"
    assert es.shorten(text, 7).splitlines() == ["run 7", "run 7", "run 7 upto",
                                                 "minimize 1.0e-6 1.0e-8 7 70", "thermo 100"]


def test_thermo_blocks_and_compare():
    log = """LAMMPS (22 Jul 2025)
Per MPI rank memory allocation (min/avg/max) = 3.1 | 3.1 | 3.1 Mbytes
   Step          Temp          E_pair
         0   1              -6.7733681
WARNING: something (src/x.cpp:1)
        10   0.98           -6.7
Loop time of 0.1 on 1 procs for 10 steps with 108 atoms
"""
    blocks = es.thermo_blocks(log)
    assert blocks == [(["Step", "Temp", "E_pair"], [[0.0, 1.0, -6.7733681], [10.0, 0.98, -6.7]])]
    assert es.compare_blocks(blocks, blocks) == (True, 2, None)
    other = [(["Step", "Temp", "E_pair"], [[0.0, 1.0, -6.7733681], [10.0, 0.98, -6.7000001]])]
    eq, n, diff = es.compare_blocks(blocks, other)
    assert (eq, n) == (False, 1) and diff.startswith("run 1 row 2 E_pair")


def test_survey_of_a_folder(tmp_path):
    for rel, text in (("examples/ok/in.runs", RUNS), ("examples/bad/in.stops", STOPS)):
        os.makedirs(tmp_path / os.path.dirname(rel))
        (tmp_path / rel).write_text(text)
    found = es.find_inputs(str(tmp_path))
    assert [rel for _, rel in found] == ["examples/bad/in.stops", "examples/ok/in.runs"]
    results = [es.survey_one(p, rel, steps=10, timeout=300, lmp=None) for p, rel in found]
    stops, runs = results
    assert runs["runs"] == "yes" and runs["mdgpu_error"] is None and runs["blockers"] == []
    assert stops["runs"] == "no"
    assert stops["mdgpu_error"] == "ERROR: in.stops:9: frobnicate: unknown command frobnicate"
    keys = [(b["line"], b["key"], b["follows"]) for b in stops["blockers"]]
    assert keys[0] == (9, "frobnicate", False)
    assert keys[1][:2] == (10, "compute nosuchcompute/xyz") and not keys[1][2]
    # the run refuses thermo's c_hot, the compute commented out: it follows from it
    assert keys[2] == (13, "run: Could not find thermo custom compute ID: hot", True)
    assert len(keys) == 3
    table = es.markdown(results)
    assert "**1 of 2** run in mdgpu" in table
    assert "| examples/ok/in.runs | yes |" in table
    ranked = es.ranking(results)
    assert [(k, n, alone) for k, n, alone in ranked] == [("compute nosuchcompute/xyz", 1, 0), ("frobnicate", 1, 0)]
