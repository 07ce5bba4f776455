"""The fault-and-bad-input suite (issue 16): hostile inputs and misuse as data.

Every case is (category, kind, payload, expectation). ``kind``:
  script  - an input script (``HEAD`` + the payload's lines) run as ``mdgpu run in.x`` in-process
            (mdgpu.cli.main in a fresh temporary directory; extra files from the case);
  data    - a data file (the payload) read by a short script;
  api     - a Python call on a tiny Simulation (a function of this module, by name);
  proc    - a subprocess (only where a process boundary is the point: signals).
The expectation is ``err(PREFIX)`` (a one-line ``ERROR: FILE:LINE: COMMAND: reason`` whose reason
starts with PREFIX, exit status 1) or ``ok(CHECK)`` (exit 0 and CHECK's stated expectation holds).

Each outcome is classified: expected, traceback (a Python traceback or an exception escaping the
CLI), hang (over the case's time limit), silent wrong (accepted where an error is expected, or a
result that differs from the stated expectation), wrong message (an error, but not the expected
one-liner), data loss (a file the case gave as input changed). The test asserts all failure
totals are zero and prints the totals per category (``pytest -s``; also in the test report's
user properties). Cases another helper's branch implements are ``xfail(REASON)``: run, counted
apart, never failing the suite (the lead flips them after merging); ``MDGPU_FAULTS_XFAIL=1``
runs the slow or memory-hungry ones too.

Messages of the number and argument-count cases are LAMMPS's own; ``test_lammps_agrees`` runs
those cases in LAMMPS (the ``lammps`` module) and checks that LAMMPS refuses them with the same
reason (numbers) or also refuses them (counts), and accepts the ``ok`` ones with the same result.
"""
from __future__ import annotations

import contextlib
import io
import os
import re
import signal
import subprocess
import sys
import textwrap
import threading
import time
from collections import Counter, defaultdict
from dataclasses import dataclass

import numpy as np
import pytest

import mdgpu
from mdgpu import cli

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RUN_XFAIL = os.environ.get("MDGPU_FAULTS_XFAIL") == "1"
LIMIT_S = 20.0  # a case taking longer is a hang (tiny systems: every case takes well under 1 s)

HEAD = """units lj
atom_style atomic
lattice fcc 0.8442
region b block 0 2 0 2 0 2
create_box 1 b
create_atoms 1 box
mass 1 1.0
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0
velocity all create 1.0 87287 loop geom
fix 1 all nve
thermo 5
"""
DATA_HEAD = "title\n\n2 atoms\n1 atom types\n\n0 3 xlo xhi\n0 3 ylo yhi\n0 3 zlo zhi\n\n"
MASSES = "Masses\n\n1 1.0\n\n"
ATOMS = "Atoms # atomic\n\n1 1 0.5 0.5 0.5\n2 1 1.5 1.5 1.5\n\n"


@dataclass
class Case:
    category: str
    kind: str
    payload: object
    expect: tuple
    files: dict | None = None
    lammps: bool = False      # run in LAMMPS too (test_lammps_agrees)
    head: bool = True         # prepend HEAD to a script
    xfail: str | None = None
    slow: bool = False        # an xfail case that is only run with MDGPU_FAULTS_XFAIL=1

    @property
    def name(self):
        return f"{self.category}:{self.kind}:{str(self.payload)[:60]!r}"


def err(prefix):
    return ("err", prefix)


def ok(check=None):
    return ("ok", check)


E_INT = "Expected integer parameter instead of '{}' in input script or data file"
E_FLOAT = "Expected floating point parameter instead of '{}' in input script or data file"
E_INT_EMPTY = "Expected integer parameter instead of NULL or empty string in input script or data file"
E_RANGE = "Integer {} in input script or data file is out of range"

CASES: list[Case] = []


def add(category, kind, payload, expect, **kw):
    CASES.append(Case(category, kind, payload, expect, **kw))


# --- numbers: LAMMPS's utils::numeric / inumeric / bnumeric rules ------------------------------
BAD_INT = ["1_0", "10abc", "1e", "0x10", "1e3", "1.0", "inf", "nan", "--5", "5-"]
BAD_FLOAT = ["1_0", "10abc", "1e", "0x1p3", "inf", "nan", "-inf", "1.2.3", "e5", "1e+"]
INT_SLOTS = [  # (command with {} for the word, expectation maker): inumeric / bnumeric slots
    "run {}", "thermo {}", "reset_timestep {}", "velocity all create 1.0 {}",
    "fix 2 all langevin 1.0 1.0 1.0 {}", "create_atoms 1 random 2 {} NULL",
    "dump 1 all atom {} d.lammpstrj", "neigh_modify every {}",
    "fix 2 all nvt temp 1 1 0.5 tchain {}", "variable n loop {}",
]
FLOAT_SLOTS = ["timestep {}", "mass 1 {}", "pair_coeff 1 1 {} 1.0", "neighbor {} bin",
               "velocity all create {} 5", "fix 2 all setforce 0.0 {} 0.0",
               "velocity all set {} 0 0", "displace_atoms all move {} 0 0",
               "fix 2 all langevin {} 1.0 1.0 5", "region r2 block 0 {} 0 1 0 1"]
for k, slot in enumerate(INT_SLOTS):
    for word in BAD_INT[:7] if k % 2 else BAD_INT[3:]:
        add("numbers", "script", slot.format(word), err(E_INT.format(word)), lammps=True)
for k, slot in enumerate(FLOAT_SLOTS):
    for word in BAD_FLOAT[:7] if k % 2 else BAD_FLOAT[3:]:
        add("numbers", "script", slot.format(word), err(E_FLOAT.format(word)), lammps=True)
for slot in ("run ''", "thermo ''"):
    add("numbers", "script", slot, err(E_INT_EMPTY), lammps=True)
add("numbers", "script", "timestep 1e400",
    err("Floating point number 1e400 in input script or data file is out of range"), lammps=True)
add("numbers", "script", "mass 1 -1e999",
    err("Floating point number -1e999 in input script or data file is out of range"), lammps=True)
# out-of-range integers and seeds: refused, never truncated to 32 bits
for slot in ("velocity all create 1.0 {}", "fix 2 all langevin 1.0 1.0 1.0 {}",
             "create_atoms 1 random 2 {} NULL", "thermo {}", "dump 1 all atom {} d.lammpstrj"):
    for word in ("2147483648", "4294967297", "99999999999999999999"):
        add("numbers", "script", slot.format(word), err(E_RANGE.format(word)), lammps=True)
for word in ("0", "-5"):
    add("numbers", "script", f"velocity all create 1.0 {word}",
        err(f"seed must be a positive integer, got {word}"), lammps=True)
add("numbers", "script", "fix 2 all langevin 1.0 1.0 1.0 0", err("random seed must be in 1..900000000"),
    lammps=True)
add("numbers", "script", "fix 2 all langevin 1.0 1.0 1.0 900000001", err("random seed must be in 1..900000000"),
    lammps=True)
add("numbers", "script", "reset_timestep 99999999999999999999",
    err(E_RANGE.format("99999999999999999999")), lammps=True)
add("numbers", "script", "run 10 start 99999999999999999999",
    err(E_RANGE.format("99999999999999999999")), lammps=True)
add("numbers", "script", "variable n loop 3000000000", err(E_RANGE.format("3000000000")), lammps=True)
add("numbers", "script", "group g id 1_0", err(""), lammps=True)
# words LAMMPS accepts: same result as the plain form (compared with LAMMPS)


def _log_rows(tmp):
    rows = []
    for line in open(tmp / "log.x"):
        if re.match(r"^\s+\d+\s+[-+0-9.e]+", line):
            rows.append([float(w) for w in line.split()])
    return rows


def same_as(text):
    """The run's thermo rows equal those of the same script with ``text`` instead (exactly)."""
    def check(tmp, case):
        ours = _log_rows(tmp)
        (tmp / "ref").mkdir()
        rc, out, errtext = _cli(tmp / "ref", HEAD + text + "\n", {})
        if rc != 0:
            return f"reference script failed: {errtext.strip()}"
        ref = _log_rows(tmp / "ref")
        return None if ours and ours == ref else f"thermo rows {ours[-1:]} differ from {ref[-1:]}"
    return check


for word, plain in (("+5", "5"), ("007", "7"), ("+0010", "10")):
    add("numbers", "script", f"run {word}", ok(same_as(f"run {plain}")), lammps=True)
for word, plain in ((".005", "0.005"), ("5e-3", "0.005"), ("+5E-3", "0.005"), ("0.50e-2", "0.005")):
    add("numbers", "script", f"timestep {word}\nrun 5", ok(same_as(f"timestep {plain}\nrun 5")), lammps=True)
add("numbers", "script", "velocity all create 1.0 +5\nrun 5", ok(same_as("velocity all create 1.0 5\nrun 5")),
    lammps=True)
add("numbers", "script", "velocity all create 1.0 2147483647 loop geom\nrun 0", ok(), lammps=False)

# --- syntax: argument counts and keywords exactly as LAMMPS -------------------------------------
ILLEGAL = [
    ("timestep 0.005 0.5", "Illegal timestep command"),
    ("timestep", "Illegal timestep command"),
    ("mass 1 1.0 2.0", "Illegal mass command: expected 2 arguments but found 3"),
    ("mass 1", "Illegal mass command: expected 2 arguments but found 1"),
    ("thermo 10 20", "Illegal thermo command"),
    ("thermo", "Illegal thermo command"),
    ("neighbor 0.3 bin 7", "Illegal neighbor command: expected 2 arguments but found 3"),
    ("neighbor 0.3", "Illegal neighbor command: expected 2 arguments but found 1"),
    ("run 10 20", "unknown run keyword 20"),
    ("run 0 junk", "unknown run keyword junk"),
    ("run 3000000000", "Invalid run command N value: 3000000000"),
    ("run 99999999999", "Invalid run command N value: 99999999999"),
    ("run 10 every 0 NULL", "run every must be a positive integer"),
    ("unfix 1 2", "Illegal unfix command"),
    ("print hello extra", "Unknown print keyword: extra"),
    ("variable a equal 1\nvariable a delete junk",
     "Illegal variable delete command: expected 2 arguments but found 3"),
    ("velocity all set 1 2 3 4", ""),
    ("velocity all zero linear 5", ""),
    ("velocity all create 1.0 5 junk", ""),
    ("velocity all create 1.0", ""),
    ("group g type 1 2 junk", ""),
    ("group g type", ""),
    ("fix 2 all nve extra", ""),
    ("fix 2 all nvt temp 1 1 0.1 extra", ""),
    ("fix 2 all setforce 0 0", ""),
    ("fix 2 all setforce 0 0 0 junk", ""),
    ("fix 2 all addforce 0 0", ""),
    ("fix 2 all aveforce 0 0 0 junk", ""),
    ("fix 2 all momentum 1 linear 1 1", ""),
    ("fix 2 all momentum 0 linear 1 1 1", ""),
    ("fix 2 all langevin 1 1 1", ""),
    ("fix 2 all langevin 1 1 1 5 zero maybe", ""),
    ("fix 2 all enforce2d extra", ""),
    ("fix 2 all wall/reflect xlo", ""),
    ("fix 2 all wall/reflect qlo EDGE", ""),
    ("fix 2 all", ""),
    ("create_atoms 1 single 0.5 0.5", ""),
    ("create_atoms 1 single 0.5 0.5 0.5 junk", ""),
    ("create_atoms 1 box junk", ""),
    ("create_atoms 5 box", ""),
    ("create_atoms 1 random -5 5 NULL", ""),
    ("pair_style lj/cut 2.5 3.0", ""),
    ("pair_style lj/cut", ""),
    ("pair_coeff 1 1 1 1 2.5 9", ""),
    ("pair_coeff 1 1 1", ""),
    ("pair_coeff 0 1 1 1", ""),
    ("pair_coeff 1 2 1 1", ""),
    ("pair_modify shift maybe", ""),
    ("pair_modify mix junk", ""),
    ("pair_modify shift yes junk", ""),
    ("neigh_modify every", ""),
    ("neigh_modify every 0", ""),
    ("neigh_modify delay -1", ""),
    ("neigh_modify check maybe", ""),
    ("neigh_modify junk 1", ""),
    ("thermo_style custom", ""),
    ("thermo_style custom step junk", ""),
    ("thermo_style", ""),
    ("thermo_modify norm", ""),
    ("thermo_modify norm maybe", ""),
    ("thermo -5", ""),
    ("dump 1 all atom 0 d.lammpstrj", "Invalid dump frequency 0"),
    ("dump 1 all atom 10", ""),
    ("dump 1 all atom 10 d.lammpstrj junk", ""),
    ("dump 1 all custom 10 d.lammpstrj", ""),
    ("dump 1 all custom 10 d.lammpstrj id junk", ""),
    ("dump 1 all atom 10 d.lammpstrj\ndump_modify 1 every 0", ""),
    ("dump 1 all atom 10 d.lammpstrj\ndump_modify 1 sort", ""),
    ("dump 1 all atom 10 d.lammpstrj\ndump_modify 1 first maybe", ""),
    ("undump 1 2", ""),
    ("undump", ""),
    ("displace_atoms all move 1 1", ""),
    ("displace_atoms all random 1 1 1 0", ""),
    ("set atom 1 type 5", ""),
    ("set atom 1 type", ""),
    ("set atom 1 vx 1 2", ""),
    ("delete_atoms", ""),
    ("delete_atoms group all junk", ""),
    ("write_data", ""),
    ("write_data d.out junk", ""),
    ("minimize 1e-4 1e-6 100", ""),
    ("minimize 1e-4 1e-6 100 1000 junk", ""),
    ("min_style", ""),
    ("min_modify dmax", ""),
    ("variable a index", ""),
    ("variable a", ""),
    ("variable n loop 0", ""),
    ("next", ""),
    ("jump", ""),
    ("label", ""),
    ("include", ""),
    ("velocity all scale", ""),
    ("velocity all ramp vx 0 1 z 0", ""),
    ("reset_timestep", ""),
    ("reset_timestep 1e3", E_INT.format("1e3")),
    ("region r2 sphere 0 0 0 1 junk", ""),
    ("region r2 block 0 1 0 1 0", ""),
    ("lattice fcc", ""),
    ("compute 1 all rdf 0", ""),
    ("compute 1 all msd junk", ""),
    ("compute 1 all pe/atom junk", ""),
    ("compute 1 all stress/atom", ""),
    ("group g empty junk", "Illegal group empty command"),
    ("group g intersect all", "Illegal group intersect command: missing argument(s)"),
    ("group g subtract all", "Illegal group subtract command: missing argument(s)"),
    ("group g type 1\ngroup g delete junk", "Illegal group delete command: too many arguments"),
    ("variable a index 1 2\nnext a nope", ""),
    ("clear junk", ""),
    ("label a b", ""),
    ("log l.log junk", ""),
    ("include a.in b.in", ""),
    ("jump SELF a b", ""),
]
for line, reason in ILLEGAL:
    add("syntax", "script", line, err(reason), lammps=True)
# LAMMPS writes the text to the file too; mdgpu does not model that: refused, never dropped
add("syntax", "script", "print hello file out.txt", err("print keyword file is not supported by mdgpu"))
add("syntax", "script", "print hello screen no", err("print keyword screen is not supported by mdgpu"))
PRE_BOX = [  # commands before the box: (script, reason); no HEAD
    ("units lj metal", "Illegal units command: expected 1 argument but found 2"),
    ("units", "Illegal units command: expected 1 argument but found 0"),
    ("atom_style atomic 5", "Invalid atom_style command"),
    ("newton on off on", "Illegal newton command"),
    ("echo none screen", "Illegal echo command: expected 1 argument but found 2"),
    ("dimension 3 2", "Dimension command expects exactly 1 argument"),
    ("boundary p p", "Illegal boundary command: expected 3 arguments but found 2"),
    ("boundary p p p p", "Illegal boundary command: expected 3 arguments but found 4"),
    ("region b block 0 1 0 1 0 1\ncreate_box 1", ""),
    ("region b block 0 1 0 1 0 1\ncreate_box 1 b junk", ""),
    ("region b block 0 1 0 1 0 1\ncreate_box 1_0 b", E_INT.format("1_0")),
    ("region b block 0 1 0 1 0 1\ncreate_box 2147483648 b", E_RANGE.format("2147483648")),
    ("region b block 0 1 0 1 0 1 junk", ""),
    ("lattice fcc 0.8 junk", ""),
    ("lattice fcc 1_0", E_FLOAT.format("1_0")),
    ("lattice", ""),
    ("read_data", ""),
    ("frobnicate 1 2", "unknown command frobnicate"),
]
for text, reason in PRE_BOX:
    add("syntax", "script", text, err(reason), head=False, lammps=True)
for text, reason in [
    ("print \"${undefined}\"", ""), ("print \"unterminated", ""), ("print $", ""),
    ("variable a equal 1+\nprint \"${a}\"", ""), ("variable a equal ((((1)\nprint \"${a}\"", ""),
("variable a equal 1e\nprint \"${a}\"", ""),
    ("variable a equal nosuchfunc(1)\nprint \"${a}\"", ""),
    ("label a\njump SELF nope", ""), ("next nope", ""),
    ("include nope.in", ""), ("fix 2 all nosuchfix", "unknown fix style nosuchfix"),
    ("pair_style nosuchpair", "unknown pair style nosuchpair"),
    ("fix 2 nogroup nve", ""), ("compute 1 all nosuchcompute", ""),
    ("thermo_style custom step c_nope\nrun 0", ""), ("unfix nope", ""), ("undump nope", ""),
]:
    add("syntax", "script", text, err(reason))
# a self-reference: LAMMPS's one-line circular-dependency error, not a RecursionError
add("syntax", "script", "variable a equal v_a\nprint \"${a}\"", err("Variable a: has a circular dependency"))
# a formula deep or long enough to exhaust a recursive evaluator
add("syntax", "script", "variable a equal " + "(" * 3000 + "1" + ")" * 3000 + "\nprint \"${a}\"", err(""))
add("syntax", "script", "variable a equal " + "+".join(["1"] * 20000) + "\nprint \"${a}\"", ok())

for text, reason in [("dump 1 all custom 1 d.lammpstrj id x\ndump_modify 1 thresh x > 1_0", E_FLOAT.format("1_0")),
                     ("region r2 sphere 0 0 0 1_0", E_FLOAT.format("1_0")),
                     ("lattice fcc 0.8 orient x 1_0 0 0", E_INT.format("1_0")),
                     ("lattice fcc 0.8 origin 0.5 1_0 0", E_FLOAT.format("1_0")),
                     ("group g id <> 1 1_0", E_INT.format("1_0")), ("set atom 1*1_0 x 1", ""),
                     ("fix 2 all momentum 1 linear 1 1 1_0", E_INT.format("1_0")),
                     ("fix 2 all wall/reflect xlo 1_0", E_FLOAT.format("1_0")),
                     ("displace_atoms all random 1 1 1 1_0", E_INT.format("1_0")),
                     ("run 5 every 1_0 NULL", E_INT.format("1_0")),
                     ("velocity all ramp vx 0 1_0 z 0 1", E_FLOAT.format("1_0"))]:
    add("numbers", "script", text, err(reason), lammps=True)
# script.py's flow commands: LAMMPS checks quit's argument and exits with it
# lmp refuses these (checked by hand with lmp 22 Jul 2025); through the Python module LAMMPS's
# quit ends the instance without its argument checks, so test_lammps_agrees leaves them out
for text in ("quit x", "quit 1_0"):
    add("syntax", "script", text, err(""))
add("syntax", "script", "quit 1 2", err("Illegal quit command: expected 0 or 1 argument but found 2"))
add("syntax", "script", "quit 3", ("exit", 3))

# --- data files (reading side) ----------------------------------------------------------------
DATA = [
    (DATA_HEAD + MASSES + ATOMS + "Velocities\n\n1 0.7\n2 0 0 0\n",
     "Incorrect format in Velocities section of data file: 1 0.7"),
    (DATA_HEAD + MASSES + ATOMS + "Velocities\n\n1 0.7 0 0 9\n2 0 0 0\n",
     "Incorrect format in Velocities section of data file: 1 0.7 0 0 9"),
    (DATA_HEAD + MASSES + ATOMS + "Velocities\n\n7 0 0 0\n2 0 0 0\n", "velocity for unknown atom id 7"),
    (DATA_HEAD + "Masses\n\n1\n\n" + ATOMS, "Invalid format in Masses section of data file: 1"),
    (DATA_HEAD + "Masses\n\n1 1.0 5\n\n" + ATOMS, "Invalid format in Masses section of data file: 1 1.0 5"),
    (DATA_HEAD + "Masses\n\n2 1.0\n\n" + ATOMS, "atom type 2 is out of range 1-1"),
    (DATA_HEAD + "Masses\n\n1 -1.0\n\n" + ATOMS, ""),
    (DATA_HEAD + "Masses\n\n1 1_0\n\n" + ATOMS, E_FLOAT.format("1_0")),
    (DATA_HEAD + MASSES + "Atoms\n\n1 1 0.5 0.5 0.5\n2 1 1 1\n", "Incorrect format in Atoms section of data file"),
    (DATA_HEAD + MASSES + "Atoms\n\n1 1 0.5 0.5 0.5\n2 1 1 1 1 7\n", "Incorrect format in Atoms section of data file"),
    (DATA_HEAD + MASSES + "Atoms\n\n1 1 0.5 0.5 0.5 0 0\n2 1 1 1 1 0 0\n",
     "Incorrect format in Atoms section of data file"),
    (DATA_HEAD + MASSES + "Atoms\n\n1 1 0.5 0.5 0.5 0 0 0\n2 1 1 1 1\n",
     "Incorrect format in Atoms section of data file"),
    (DATA_HEAD + MASSES + "Atoms\n\n1 5 0.5 0.5 0.5\n2 1 1 1 1\n", "atom type 5 is out of range 1-1"),
    (DATA_HEAD + MASSES + "Atoms\n\n1 0 0.5 0.5 0.5\n2 1 1 1 1\n", "atom type 0 is out of range 1-1"),
    (DATA_HEAD + MASSES + "Atoms\n\n3000000000 1 0.5 0.5 0.5\n2 1 1 1 1\n", E_RANGE.format("3000000000")),
    (DATA_HEAD + MASSES + "Atoms\n\n0 1 0.5 0.5 0.5\n2 1 1 1 1\n", "Invalid atom ID 0 in line 1 of Atoms section"),
    (DATA_HEAD + MASSES + "Atoms\n\n-4 1 0.5 0.5 0.5\n2 1 1 1 1\n", "Invalid atom ID -4 in line 1 of Atoms section"),
    (DATA_HEAD + MASSES + "Atoms\n\n1 1 0.5 0.5 0.5\n1 1 1 1 1\n", "Duplicate atom IDs exist"),
    (DATA_HEAD + MASSES + "Atoms\n\n1 1 0.5 0.5 0.5 3000000000 0 0\n2 1 1 1 1 0 0 0\n",
     E_RANGE.format("3000000000")),
    (DATA_HEAD + MASSES + "Atoms\n\n1 1 0.5 0.5 0x1\n2 1 1 1 1\n", E_FLOAT.format("0x1")),
    (DATA_HEAD + MASSES + "Atoms\n\n1 1 0.5 0.5 1_0\n2 1 1 1 1\n", E_FLOAT.format("1_0")),
    (DATA_HEAD + MASSES + "Atoms\n\n1 1 0.5 0.5 inf\n2 1 1 1 1\n", E_FLOAT.format("inf")),
    (DATA_HEAD + MASSES + "Atoms\n\n1 1 0.5 0.5 0.5\n", "section Atoms ends after 1 of 2 lines"),
    (DATA_HEAD.replace("2 atoms", "-2 atoms"), "Unknown identifier in data file: -2 atoms"),
    (DATA_HEAD.replace("1 atom types", "-1 atom types"), "Unknown identifier in data file: -1 atom types"),
    (DATA_HEAD.replace("2 atoms", "1_0 atoms"), "Unknown identifier in data file: 1_0 atoms"),
    (DATA_HEAD.replace("2 atoms", "3000000000 atoms"), "3000000000 atoms: more than 32-bit atom ids allow"),
    (DATA_HEAD.replace("2 atoms", "99999999999999999999 atoms"), E_RANGE.format("99999999999999999999")),
    (DATA_HEAD.replace("1 atom types", "3000000000 atom types"), E_RANGE.format("3000000000")),
    (DATA_HEAD.replace("0 3 xlo xhi", "0 3 xlo xhi junk"), "unknown header line"),
    (DATA_HEAD.replace("0 3 xlo xhi", "3 0 xlo xhi"), ""),
    (DATA_HEAD + MASSES + "Atoms\n\n1 1 0.5 0.5 0.5\n2 1 1 1 1\n\nBonds\n\n", ""),
    (DATA_HEAD + MASSES + "Nonsense\n\n", "unknown section 'Nonsense'"),
    (DATA_HEAD + "Velocities\n\n1 0 0 0\n2 0 0 0\n\n" + ATOMS, "the Velocities section must follow"),
]
for text, reason in DATA:
    add("files", "data", text, err(reason), lammps=True)


def velocities_are(expected):
    def check(tmp, case):
        out = open(tmp / "out.data").read().split("Velocities")[1]
        got = [tuple(float(w) for w in line.split()[1:]) for line in out.splitlines() if line.strip()]
        return None if got == expected else f"velocities {got} != {expected}"
    return check


add("files", "data", DATA_HEAD + MASSES + ATOMS + "Velocities\n\n1 0.7 0 0\n2 0 0 -0.25\n",
    ok(velocities_are([(0.7, 0.0, 0.0), (0.0, 0.0, -0.25)])))
add("files", "data", DATA_HEAD + ATOMS, err("mass is not set for atom type 1"))  # missing Masses: at run
for text, reason in [
    ("read_data nope.data", "cannot open data file nope.data"),
    ("include missing.in", ""),
]:
    add("files", "script", text, err(reason), head=False)
add("files", "script", "include inc.in", err(""), head=False,
    files={"inc.in": b"\xff\xfe\x00garbage\x00\n"})
add("files", "script", "read_data bin.data", err(""), head=False,
    files={"bin.data": b"\x00\x01\x02\xff\xfe" * 40})
add("files", "script", "units lj\nlog data.keep\nread_data data.keep", err(""), head=False,
    files={"data.keep": (DATA_HEAD + MASSES + ATOMS).encode()})
add("files", "script", "units lj\nread_data data.keep\npair_style lj/cut 2.5\npair_coeff 1 1 1 1\n"
    "write_data data.keep", err("data file data.keep is an input file"), head=False,
    files={"data.keep": (DATA_HEAD + MASSES + ATOMS).encode()})
add("files", "script", "units lj\nread_data data.keep\ndump 1 all atom 1 data.keep\nrun 0", err(""),
    head=False, files={"data.keep": (DATA_HEAD + MASSES + ATOMS).encode()})

# --- physics -----------------------------------------------------------------------------------
for text, reason in [
    ("mass 1 0", ""), ("mass 1 -1", ""), ("timestep -1", ""), ("timestep 0", ""),
    ("pair_coeff 1 1 1.0 0.0", ""), ("pair_coeff 1 1 1.0 -1.0", ""), ("pair_coeff 1 1 1.0 1.0 -2.5", ""),
    ("pair_style lj/cut -1", ""), ("velocity all create -1 5", ""),
    ("fix 2 all nvt temp -1 1 0.1", ""), ("fix 2 all nvt temp 1 1 -0.1", ""),
    ("fix 2 all langevin -1 1 1 5", ""), ("fix 2 all langevin 1 1 0 5", ""),
    ("fix 2 all temp/rescale 0 1 1 0.1 1.0", ""), ("neighbor -1 bin", ""),
    ("region r2 sphere 0 0 0 -1", ""),
    ("set atom 1 x 0.0001\nset atom 2 x 0.0001\nset atom 2 y 0.0\nset atom 1 y 0.0\n"
     "set atom 1 z 0\nset atom 2 z 0\nrun 1", ""),
]:
    add("physics", "script", text, err(reason))
# dt 100: every atom crosses the box many times per step. LAMMPS's pbc() maps an atom back by one
# period only, the exchange drops the ones still outside, and thermo stops the run with its message.
add("physics", "script", "timestep 100\nrun 6", err("Lost atoms: original 32 current 0"), lammps=True)
add("physics", "script", "pair_coeff 1 1 1.0 1e30\nrun 1", err(""))  # one line (its wording: iosafety)
add("physics", "script", "run 0", ok(same_as("run 0")))
add("physics", "script", "velocity all create 0.0 5\nrun 5", ok())

# --- resources ---------------------------------------------------------------------------------
for text, reason in [
    ("run 1e20", E_INT.format("1e20")),
    ("run 100000000000000000000", E_RANGE.format("100000000000000000000")),
    ("run 2147483648", "Invalid run command N value: 2147483648"),
    ("reset_timestep 9223372036854775000\nrun 1000", "Too many timesteps"),
    ("run 10 upto 9223372036854775807", ""),
    ("fix 2 all nvt temp 1 1 0.1 tchain 1e12", E_INT.format("1e12")),
    ("fix 2 all nvt temp 1 1 0.1 tchain 3000000000", E_RANGE.format("3000000000")),
    ("variable n loop 1e20", E_INT.format("1e20")),
    ("create_atoms 1 random 3000000000 5 NULL", ""),
    ("compute 1 all rdf 3000000000", ""),
]:
    add("resources", "script", text, err(reason), lammps=reason.startswith(("Expected", "Integer", "Invalid")))
for text in ["region b block 0 1 0 1 0 1\ncreate_box 1000000 b",
             "lattice fcc 0.8442\nregion b block 0 600 0 600 0 600\ncreate_box 1 b\ncreate_atoms 1 box",
             "region b block 0 10000 0 10000 0 10000\ncreate_box 1 b\ncreate_atoms 1 single 1 1 1\n"
             "mass 1 1\npair_style lj/cut 0.001\npair_coeff 1 1 1 1\nrun 1"]:
    add("resources", "script", text, err(""), head=False)
add("resources", "script", "label a\nvariable i loop 3000\nnext i\njump SELF a", ok(), head=False)

# --- API ---------------------------------------------------------------------------------------


def _sim():
    return mdgpu.Simulation.from_string(HEAD, backend="reference")


def _interactive():
    from mdgpu.interactive import Interactive
    return Interactive(_sim(), chunk=5)


def api_case(name, call, expect, xfail=None):
    add("api", "api", name, expect, xfail=xfail)
    API[name] = call


API = {}
for bad in (1.5, "10", None, -1, True, [10], float("nan")):
    api_case(f"sim.run({bad!r})", lambda b=bad: _sim().run(b), err(""))
api_case("sim.run(2**40)", lambda: _sim().run(2**40), err("Invalid run command N value: 1099511627776"))
api_case("sim.run(5, start=-1)", lambda: _sim().run(5, start=-1), err("Invalid run command start value: -1"))
api_case("sim.run(5, callback=1)", lambda: _sim().run(5, callback=1), err(""))
api_case("sim.run(5, every=2)", lambda: _sim().run(5, every=2), err(""))
api_case("sim.command(5)", lambda: _sim().command(5), err(""))
api_case("sim.command('run 1\\nrun 1')", lambda: _sim().command("run 1\nrun 2"), err(""))
api_case("sim.command('timestep 0.005 0.5')", lambda: _sim().command("timestep 0.005 0.5"),
         err("Illegal timestep command"))
api_case("sim.command('run 1_0')", lambda: _sim().command("run 1_0"), err(E_INT.format("1_0")))
api_case("sim.commands_list('run 1')", lambda: _sim().commands_list("run 1"), err(""))
api_case("sim.get_thermo('nope')", lambda: _sim().get_thermo("nope"), err(""))
api_case("sim.extract_atom('nope')", lambda: _sim().extract_atom("nope"), err(""))
api_case("sim.extract_global('nope')", lambda: _sim().extract_global("nope"), err(""))
api_case("sim.file('missing.in')", lambda: _sim().file("missing.in"), err(""))
api_case("Simulation.from_string('bogus')", lambda: mdgpu.Simulation.from_string("bogus", backend="reference"),
         err("unknown command bogus"))
api_case("Simulation.from_string(backend='nope')",
         lambda: mdgpu.Simulation.from_string(HEAD, backend="nope"), err(""))
api_case("Simulation.from_string(precision='quad')",
         lambda: mdgpu.Simulation.from_string(HEAD, backend="reference", precision="quad"), err(""))
api_case("Simulation.from_string(threads=0)",
         lambda: mdgpu.Simulation.from_string(HEAD, backend="cpu", threads=0), err(""))


def _check_negative_target():
    it = _interactive()
    it.sim.command("unfix 1")
    it.sim.command("fix 1 all nvt temp 1.0 1.0 0.5")
    it.set_temperature(-1.0)


def _target_kept():
    it = _interactive()
    it.sim.command("unfix 1")
    it.sim.command("fix 1 all nvt temp 1.0 1.0 0.5")
    try:
        it.set_temperature(-1.0)
    except mdgpu.MdgpuError:
        pass
    fix = [f for f in it.sim.fixes if f.style == "nvt"][0]
    if (fix.t_start, fix.t_stop) != (1.0, 1.0) or it.log:
        raise AssertionError(f"refused target changed the thermostat: {fix.t_start} {fix.t_stop} {it.log}")


api_case("Interactive.set_temperature(-1)", _check_negative_target,
         err("thermostat target temperature must not be negative"))
api_case("Interactive.set_temperature(-1) leaves the thermostat", _target_kept, ok())
for name, call in [
    ("Interactive.set_temperature('hot')", lambda: _interactive().set_temperature("hot")),
    ("Interactive.set_temperature(nan)", lambda: _interactive().set_temperature(float("nan"))),
    ("Interactive.set_timestep(0)", lambda: _interactive().set_timestep(0.0)),
    ("Interactive.set_timestep(-0.001)", lambda: _interactive().set_timestep(-0.001)),
    ("Interactive.set_timestep(inf)", lambda: _interactive().set_timestep(float("inf"))),
    ("Interactive.set_pair(1, 5, 1, 1)", lambda: _interactive().set_pair(1, 5, 1.0, 1.0)),
    ("Interactive.set_pair(1, 1, 1, 0)", lambda: _interactive().set_pair(1, 1, 1.0, 0.0)),
    ("Interactive.set_pair(1.5, 1, 1, 1)", lambda: _interactive().set_pair(1.5, 1, 1.0, 1.0)),
    ("Interactive.rescale_velocities(-2)", lambda: _interactive().rescale_velocities(-2.0)),
    ("Interactive.advance(-1)", lambda: _interactive().advance(-1)),
    ("Interactive.rewind(1000)", lambda: _interactive().rewind(1000)),
    ("Interactive(chunk=0)", lambda: __import__("mdgpu.interactive").interactive.Interactive(_sim(), chunk=0)),
]:
    api_case(name, call, err(""))


def _run_after_close():
    sim = mdgpu.Simulation.from_string(HEAD + "dump 1 all atom 1 d.lammpstrj\nrun 2", backend="reference")
    sim.close()
    sim.run(3)
    frames = open("d.lammpstrj").read().count("ITEM: TIMESTEP")
    if frames != 6:
        raise AssertionError(f"dump has {frames} frames after close and run, expected 6")


api_case("sim.run() after sim.close() keeps the dump", _run_after_close, ok())

# --- threads -----------------------------------------------------------------------------------


def _two_threads():
    sim = _sim()
    errors = []

    def go():
        try:
            sim.run(20)
        except mdgpu.MdgpuError as exc:
            errors.append(str(exc))
    ts = [threading.Thread(target=go) for _ in range(2)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    # the second call is refused while the first runs, or runs after it: never both at once
    if sim.step != 20 * (2 - len(errors)) or len(errors) > 1:
        raise AssertionError(f"two concurrent runs: step {sim.step}, errors {errors}")


def _blown_up_player():
    """An Interactive whose background run has stopped on its error (timestep 100 loses
    every atom), the error not yet handed over."""
    it = _interactive()
    it.sim.command("timestep 100")
    it.play()
    for _ in range(2000):
        if not it.playing:
            return it
        time.sleep(0.005)
    raise AssertionError("the background run did not stop on its error")


def _play_error():
    _interactive_error("wait")


def _interactive_error(where):
    it = _blown_up_player()
    if where == "wait":
        it.wait()
    elif where == "pause":
        it.pause()
    elif where == "play":
        it.play()
    raise AssertionError(f"{where}() did not raise the background run's error")


def _interactive_error_once():
    """The error is handed over once: the next pause() is quiet and play() runs again."""
    it = _blown_up_player()
    try:
        it.wait()
    except mdgpu.MdgpuError as exc:
        if not str(exc).endswith("Lost atoms: original 32 current 0"):
            raise AssertionError(f"wrong error {exc}") from None
    else:
        raise AssertionError("wait() did not raise")
    it.pause()
    if it.wait(0.0) is not True:
        raise AssertionError("wait() with no background run must return True")
    it.sim.dt = 0.005
    it.rewind(it.sim.step - min(it.checkpoints))
    it.play()
    it.pause()


def _interactive_wait_timeout():
    it = _interactive()
    it.play()
    try:
        if it.wait(0.05) is not False:
            raise AssertionError("wait(0.05) on a running player must return False")
    finally:
        it.pause()


add("threads", "api", "two threads call sim.run()", ok())
API["two threads call sim.run()"] = _two_threads


def thread_case(name, call, expect):
    add("threads", "api", name, expect)
    API[name] = call


thread_case("interactive thread error reaches wait()", _play_error, err("Lost atoms: original 32 current 0"))
for _where in ("pause", "play"):
    thread_case(f"interactive thread error reaches {_where}()", lambda w=_where: _interactive_error(w),
                err("Lost atoms: original 32 current 0"))
thread_case("interactive thread error is handed over once", _interactive_error_once, ok())
thread_case("interactive wait(timeout) while playing", _interactive_wait_timeout, ok())
for _call, _reason in [
    (lambda it: it.play(0), "steps_per_frame must be at least 1, got 0"),
    (lambda it: it.play(2.5), "steps_per_frame must be an integer, got 2.5"),
    (lambda it: it.advance(1.5), "advance steps must be an integer, got 1.5"),
    (lambda it: it.advance("10"), "advance steps must be an integer, got '10'"),
    (lambda it: it.rewind(True), "rewind steps must be an integer, got True"),
    (lambda it: it.wait(-1), "timeout must not be negative, got -1"),
    (lambda it: it.wait("1"), "timeout must be a number, got '1'"),
    (lambda it: it.set_temperature(-1.0), "thermostat target temperature must not be negative, got -1"),
    (lambda it: it.set_temperature(float("nan")), "temperature must be finite, got nan"),
    (lambda it: it.set_timestep(0), "timestep must be positive"),
    (lambda it: it.set_pair(1, 2, 1.0, 1.0), "atom type 2 is out of range 1-1"),
    (lambda it: it.rescale_velocities("2"), "velocity factor must be a number, got '2'"),
]:
    api_case(f"interactive setter: {_reason}", lambda c=_call: c(_interactive()), err(_reason))


def _interactive_chunk0():
    from mdgpu.interactive import Interactive
    Interactive(_sim(), chunk=0)


api_case("interactive Interactive(sim, chunk=0)", _interactive_chunk0, err("chunk must be at least 1, got 0"))
add("threads", "cli", ["run", "in.x", "--threads", "0"], err("mdgpu: --threads must be at least 1"))
add("threads", "cli", ["run", "in.x", "--threads", "-3"], err("mdgpu: --threads must be at least 1"))
add("threads", "cli", ["run", "in.x", "--threads", "64", "--backend", "cpu"], err(""))
add("threads", "cli", ["run", "in.x", "--threads", "x"], ("exit", 2))  # argparse's usage error
add("api", "cli", ["run", "in.x", "--precision", "quad"], err(""))
add("api", "cli", ["run", "in.x", "--backend", "nope"], err(""))
add("api", "cli", ["run", "nope.in"], err("mdgpu: cannot open input script nope.in"))
add("api", "cli", ["run", "in.x", "-var"], ("exit", 2))
add("api", "cli", ["run", "in.x", "--screen", "yes"], err("mdgpu: --screen takes only 'none'"))

# --- signals, files written, cache (the iosafety branch; run in subprocesses) -------------------
for sig in ("SIGTERM", "SIGHUP", "SIGINT"):
    add("signals", "proc", sig, ("signal", sig))
add("files", "proc", "log-truncates-include", ("data_loss",))
add("cache", "proc", "corrupt numba cache", ("cache",))


# --- the runner --------------------------------------------------------------------------------
class _Hang(Exception):
    pass


def _alarm(signum, frame):
    raise _Hang()


def _cli(tmp, script, files, argv=None):
    """Run ``mdgpu run`` in-process in ``tmp``: (exit status, stdout, stderr)."""
    (tmp / "in.x").write_text(script)
    for name, data in (files or {}).items():
        (tmp / name).write_bytes(data)
    out, errs = io.StringIO(), io.StringIO()
    old = os.getcwd()
    os.chdir(tmp)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(errs):
            try:
                rc = cli.main(argv or ["run", "in.x", "--log", "log.x", "--backend", "reference"])
            except SystemExit as exc:
                rc = exc.code
    finally:
        os.chdir(old)
    return rc, out.getvalue(), errs.getvalue()


ERROR_LINE = re.compile(r"^ERROR: (?:(\S+?):(\d+): (\S+): )?(.*)$")


def _classify_error(expect, rc, errtext):
    lines = [ln for ln in errtext.splitlines() if ln.strip()]
    if "Traceback" in errtext:
        return "traceback", errtext[-300:]
    if rc == 0 or not lines:
        return "silent_wrong", f"accepted (exit {rc}), expected an error {expect[1]!r}"
    if len(lines) != 1 or rc != 1:
        return "wrong_message", f"exit {rc}, stderr {errtext[-300:]!r}"
    m = ERROR_LINE.match(lines[0])
    reason = m.group(4) if m else ""
    # a data file's errors name the data file's line before the reason
    reason = re.sub(r"^[^\s:]+\.data(?::\d+)?: ", "", reason)
    if not m or not reason.startswith(expect[1]):
        return "wrong_message", f"{lines[0]!r} does not give {expect[1]!r}"
    return "expected", None


def run_case(case: Case, tmp):
    """Run one case in directory ``tmp``: (outcome, detail)."""
    if case.kind == "proc":
        return _run_proc(case, tmp)
    files = dict(case.files or {})
    if case.kind == "data":
        files["case.data"] = case.payload.encode()
        script = ("units lj\nread_data case.data\npair_style lj/cut 1.0\npair_coeff 1 1 1.0 1.0\n"
                  "run 0\nwrite_data out.data\n")
    elif case.kind == "script":
        script = (HEAD if case.head else "") + case.payload + "\n"
    else:
        script = HEAD
    before = {name: data for name, data in files.items()}
    signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, LIMIT_S)
    try:
        if case.kind == "api":
            rc, errtext = _api(case, tmp)
        elif case.kind == "cli":
            rc, _, errtext = _cli(tmp, HEAD + "run 1\n", files, case.payload)
        else:
            rc, _, errtext = _cli(tmp, script, files)
    except _Hang:
        return "hang", f"over {LIMIT_S} s"
    except BaseException as exc:  # anything escaping the CLI is a traceback for the user
        return "traceback", f"{type(exc).__name__}: {str(exc)[:200]}"
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
    for name, data in before.items():
        if not (tmp / name).exists() or (tmp / name).read_bytes() != data:
            return "data_loss", f"{name} changed"
    kind = case.expect[0]
    if kind == "err":
        return _classify_error(case.expect, rc, errtext)
    if kind == "exit":
        if "Traceback" in errtext:
            return "traceback", errtext[-300:]
        return ("expected", None) if rc == case.expect[1] else ("wrong_message", f"exit {rc}")
    if "Traceback" in errtext:
        return "traceback", errtext[-300:]
    if rc != 0:
        return "wrong_message", f"expected success, got exit {rc}: {errtext.strip()[-300:]}"
    check = case.expect[1]
    problem = check(tmp, case) if check else None
    return ("silent_wrong", problem) if problem else ("expected", None)


def _api(case, tmp):
    """Call the case's API function in ``tmp``; MdgpuError -> (1, 'ERROR: reason')."""
    old = os.getcwd()
    os.chdir(tmp)
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            API[case.payload]()
        return 0, ""
    except mdgpu.MdgpuError as exc:
        text = str(exc)
        return 1, "ERROR: " + text if "\n" not in text else "ERROR: " + text + "\n(multi-line)"
    finally:
        os.chdir(old)


def _run_proc(case, tmp):
    env = dict(os.environ, PYTHONPATH=ROOT)
    if case.expect[0] == "signal":
        (tmp / "in.x").write_text(HEAD + "thermo 1\ndump 1 all atom 1 d.lammpstrj\nrun 100000000\n")
        p = subprocess.Popen([sys.executable, "-m", "mdgpu", "run", "in.x", "--log", "log.x",
                              "--backend", "reference"], cwd=tmp, env=env,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        # the signal arrives mid-run: once the dump holds a few frames (a loaded machine may
        # take long to start the run; a fixed sleep would signal the set-up instead)
        deadline = time.monotonic() + 180.0
        while time.monotonic() < deadline and p.poll() is None:
            dump = tmp / "d.lammpstrj"
            if dump.exists() and dump.read_text().count("ITEM: TIMESTEP") >= 3:
                break
            time.sleep(0.2)
        p.send_signal(getattr(signal, case.payload))
        try:
            _, errtext = p.communicate(timeout=120)
        except subprocess.TimeoutExpired:
            p.kill()
            return "hang", "no exit after the signal"
        if "Traceback" in errtext:
            return "traceback", errtext[-300:]
        m = re.search(r"(?:terminated|interrupted)(?: by SIG[A-Z]+)? at step (\d+)", errtext)
        if not m:
            return "wrong_message", errtext[-200:]
        step = int(m.group(1))
        status = {"SIGTERM": 143, "SIGHUP": 129, "SIGINT": 130}[case.payload]
        if p.returncode != status:
            return "wrong_message", f"exit status {p.returncode}, expected {status}"
        rows = [r for r in _log_rows(tmp) if len(r) > 1]
        frames = open(tmp / "d.lammpstrj").read().count("ITEM: TIMESTEP")
        if not rows or rows[-1][0] < step or frames < step + 1:
            return "data_loss", f"step {step}: last log row {rows[-1][0] if rows else None}, {frames} frames"
        return "expected", None
    if case.payload == "log-truncates-include":
        inc = HEAD + "run 0\n"
        (tmp / "inc.in").write_text(inc)
        (tmp / "in.x").write_text("include inc.in\n")
        p = subprocess.run([sys.executable, "-m", "mdgpu", "run", "in.x", "--log", "inc.in",
                            "--backend", "reference"], cwd=tmp, env=env, capture_output=True, text=True,
                           timeout=60)
        if (tmp / "inc.in").read_text() != inc:
            return "data_loss", "--log truncated the included script"
        return ("expected", None) if p.returncode == 1 else ("wrong_message", p.stderr[-200:])
    if case.payload == "corrupt numba cache":
        # a cached kernel whose entries are garbled after the first run: the next run warns in
        # one line, compiles again and gets the same answer; the one after loads the new entry
        (tmp / "kern.py").write_text("from numba import njit\n\n\n@njit(cache=True)\n"
                                     "def f(x):\n    return 2.0 * x + 1.0\n")
        (tmp / "use.py").write_text("import mdgpu  # noqa: F401  (installs the cache check)\n"
                                    "import kern\nprint(kern.f(20.5))\n")
        cenv = dict(env, NUMBA_CACHE_DIR=str(tmp / "cache"), PYTHONPATH=f"{ROOT}{os.pathsep}{tmp}")

        def use():
            return subprocess.run([sys.executable, "use.py"], cwd=tmp, env=cenv, capture_output=True,
                                  text=True, timeout=120)
        runs = [use()]
        entries = [q for q in (tmp / "cache").rglob("*") if q.suffix in (".nbi", ".nbc")]
        if not entries:
            return "wrong_message", "the first run left no cache entry"
        for q in entries:
            q.write_bytes(b"\x00garbled\x00" * 3)
        runs += [use(), use()]
        for r in runs:
            if "Traceback" in r.stderr:
                return "traceback", r.stderr[-300:]
            if r.returncode != 0 or r.stdout.strip() != "42.0":
                return "silent_wrong", f"exit {r.returncode}, printed {r.stdout.strip()!r}"
        warned = [r.stderr.count("WARNING: numba cache entry") for r in runs]
        if warned != [0, 1, 0] or len(runs[1].stderr.strip().splitlines()) != 1:
            return "wrong_message", f"cache warnings per run {warned}: {runs[1].stderr[-200:]}"
        return "expected", None
    return "xfail_not_built", "no subprocess scenario"


FAILURES = ("traceback", "hang", "silent_wrong", "data_loss", "wrong_message")


@pytest.mark.parametrize("word,value", [(".5", 0.5), ("5.", 5.0), ("+5", 5.0), ("-5e-3", -0.005), ("1E5", 1e5),
                                        ("007", 7.0), ("1e-400", 0.0)])
def test_numbers_lammps_accepts(word, value):
    from mdgpu import parse
    assert parse.number(word) == value


@pytest.mark.parametrize("word,value", [("+7", 7), ("-0", 0), ("2147483647", 2**31 - 1), ("-2147483648", -2**31)])
def test_integers_lammps_accepts(word, value):
    from mdgpu import parse
    assert parse.integer(word) == value
    assert parse.bigint(word) == value


def test_bigint_bounds():
    from mdgpu import parse
    assert parse.bigint("9223372036854775807") == 2**63 - 1
    with pytest.raises(mdgpu.MdgpuError, match="out of range"):
        parse.bigint("9223372036854775808")
    with pytest.raises(mdgpu.MdgpuError, match="out of range"):
        parse.integer("2147483648")


def test_enough_cases_in_every_category():
    counts = Counter(c.category for c in CASES)
    assert len(CASES) >= 250, len(CASES)
    for cat in ("syntax", "numbers", "physics", "resources", "files", "signals", "api", "threads", "cache"):
        assert counts[cat] > 0, cat


def test_fault_suite(tmp_path, record_property):
    totals = defaultdict(Counter)
    xfails = defaultdict(Counter)
    problems, xpassed = [], []
    for k, case in enumerate(CASES):
        if case.xfail and case.slow and not RUN_XFAIL:
            xfails[case.category]["not run"] += 1
            continue
        tmp = tmp_path / f"c{k}"
        tmp.mkdir()
        outcome, detail = run_case(case, tmp)
        if case.xfail:
            xfails[case.category]["xpass (flip it)" if outcome == "expected" else "xfail"] += 1
            if outcome == "expected":
                xpassed.append(case.name)
            continue
        totals[case.category][outcome] += 1
        if outcome != "expected":
            problems.append(f"{outcome:13s} {case.name}: {detail}")
    with open(os.environ.get("MDGPU_FAULTS_PROBLEMS", os.devnull), "w") as fh:
        fh.write("\n".join(problems + ["xpass " + n for n in xpassed]))
    grand = Counter()
    for c in totals.values():
        grand.update(c)
    lines = ["fault suite totals (per category: " + ", ".join(("expected",) + FAILURES) + "; xfail)"]
    for cat in sorted(set(totals) | set(xfails)):
        row = " ".join(f"{o}={totals[cat][o]}" for o in ("expected",) + FAILURES)
        lines.append(f"  {cat:10s} {row}  xfail: {dict(xfails[cat])}")
    lines.append("  total      " + " ".join(f"{o}={grand[o]}" for o in ("expected",) + FAILURES))
    report = "\n".join(lines)
    print("\n" + report)
    record_property("fault_totals", {o: grand[o] for o in ("expected",) + FAILURES})
    record_property("fault_report", report)
    assert not problems, "\n".join(problems)
    for outcome in FAILURES:
        assert grand[outcome] == 0, outcome


# expectations written in LAMMPS's words: LAMMPS's message must start with them
LAMMPS_WORDING = ("Expected ", "Integer ", "Floating ", "Illegal ", "Invalid ", "Incorrect ", "Duplicate ",
                  "Unknown identifier")


def _lammps_cases():
    return [c for c in CASES if c.lammps and not c.xfail and c.kind in ("script", "data")]


def test_lammps_agrees(tmp_path):
    """The expectations of the number, count and accepted-form cases are LAMMPS's behaviour."""
    from mdgpu.lammps_engine import new_lammps
    disagreements = []
    for case in _lammps_cases():
        text = (HEAD if case.head else "") + case.payload + "\n"
        if case.kind == "data":
            (tmp_path / "case.data").write_text(case.payload)
            text = (f"units lj\nread_data {tmp_path / 'case.data'}\npair_style lj/cut 1.0\n"
                    "pair_coeff 1 1 1.0 1.0\nrun 0\n")
        lmp = new_lammps()
        try:
            lmp.commands_string(text.replace("d.lammpstrj", os.devnull))
            message = None
        except Exception as exc:  # the lammps module raises its own exception type
            message = re.sub(r"^ERROR( on proc \d+)?: ", "", str(exc).strip().splitlines()[0]).split(" (src/")[0]
        finally:
            lmp.close()
        if case.expect[0] == "ok":
            if message is not None:
                disagreements.append(f"{case.name}: LAMMPS refuses it: {message}")
        elif message is None:
            disagreements.append(f"{case.name}: LAMMPS accepts it")
        elif case.expect[1].startswith(LAMMPS_WORDING) and not message.startswith(case.expect[1]):
            disagreements.append(f"{case.name}: LAMMPS says {message!r}")
    assert not disagreements, "\n".join(disagreements)
