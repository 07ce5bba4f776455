"""User mistakes: one line ``FILE:LINE: COMMAND: reason``, exit status 1, no traceback."""
import os
import subprocess
import sys
import textwrap

import pytest

from conftest import script_error, write

HEAD = """units lj
lattice fcc 0.8442
region box block 0 3 0 3 0 3
create_box 1 box
create_atoms 1 box
mass 1 1.0
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0
"""


def cli(path, *extra):
    if "--log" not in extra:
        extra = ("--log", "none") + extra
    return subprocess.run([sys.executable, "-m", "mdgpu", "run", path, *extra],
                          capture_output=True, text=True, timeout=300)


ACCEPTANCE = {
    "unknown_command": ("units lj\nfrobnicate 3\n", 2, "frobnicate", "unknown command frobnicate"),
    "missing_pair_coeff": (HEAD.replace("pair_coeff 1 1 1.0 1.0\n", "") + "run 10\n", 8, "run",
                           "pair coefficients are not set for type pair 1 1"),
    "run_before_create_box": ("units lj\nlattice fcc 0.8442\nrun 10\n", 3, "run",
                              "the simulation box is not defined yet (create_box comes first)"),
    "two_atoms_one_spot": ("units lj\nregion box block 0 10 0 10 0 10 units box\ncreate_box 1 box\n"
                           "create_atoms 1 single 1 1 1 units box\ncreate_atoms 1 single 5 5 5 units box\n"
                           "create_atoms 1 single 1 1 1 units box\nmass 1 1.0\npair_style lj/cut 2.5\n"
                           "pair_coeff 1 1 1.0 1.0\nfix 1 all nve\nrun 10\n", 11, "run",
                           "atoms 1 and 3 are at the same position (1, 1, 1): the pair force is infinite"),
}


@pytest.mark.parametrize("case", sorted(ACCEPTANCE))
def test_acceptance_errors_on_the_command_line(tmp_path, case):
    text, line, cmd, reason = ACCEPTANCE[case]
    path = write(tmp_path, text, "in.bad")
    res = cli(path)
    assert res.returncode == 1
    assert res.stderr == f"ERROR: {path}:{line}: {cmd}: {reason}\n"
    assert "Traceback" not in res.stdout + res.stderr
    assert "Step" not in res.stdout  # caught before any step


ERRORS = [
    ("fix 2 all nvt/asphere temp 1 1 0.1\n", "fix", "fix style nvt/asphere is not supported by mdgpu"),
    ("fix 2 all bogus\n", "fix", "unknown fix style bogus"),
    ("fix 2 mobile nve\n", "fix", "could not find group ID mobile"),
    ("compute 1 all temp/drude\n", "compute", "compute style temp/drude is not supported by mdgpu"),
    ("pair_style lj/cut/coul/long 2.5\n", "pair_style", "pair_style lj/cut/coul/long is not supported by mdgpu (supported: lj/cut, lj/smooth/linear, soft)"),
    ("pair_style eam/alloy/omp\n", "pair_style", "pair_style eam/alloy/omp is not supported by mdgpu (supported: lj/cut, lj/smooth/linear, soft)"),
    ("pair_style lj/bogus 2.5\n", "pair_style", "unknown pair style lj/bogus"),
    ("fix 3 all rigid/nve single\n", "fix", "fix style rigid/nve is not supported by mdgpu"),
    ("pair_coeff 2 2 1.0 1.0\n", "pair_coeff", "atom type 2 is out of range 1-1"),
    ("pair_coeff 1 1 1.0 abc\n", "pair_coeff", "Expected floating point parameter instead of 'abc' in input script or data file"),
    ("pair_coeff 1 1 1.0 nan\n", "pair_coeff", "Expected floating point parameter instead of 'nan' in input script or data file"),
    ("pair_coeff 1 1 1.0 -1\n", "pair_coeff", "sigma must be positive, got -1.0"),
    ("mass 1 0\n", "mass", "mass must be positive, got 0"),
    ("timestep inf\n", "timestep", "Expected floating point parameter instead of 'inf' in input script or data file"),
    ("thermo_style custom step c_myke[*]\n", "thermo_style", "Unknown keyword 'c_myke[*]' in thermo_style custom command"),
    ("thermo_style custom step bogus\n", "thermo_style", "unknown thermo keyword bogus"),
    ("neigh_modify every 0\n", "neigh_modify", "every must be a positive integer, got 0"),
    ("velocity all create 1.0 -5\n", "velocity", "seed must be a positive integer, got -5"),
    ("velocity all create 1.0 5 bias yes\n", "velocity", "Cannot use velocity bias command without temp keyword"),
    ("dump 1 all xyz 10 out.xyz\n", "dump", "dump style xyz is not supported by mdgpu"),
    ("run -5\n", "run", "number of steps must not be negative, got -5"),
    ("run 10 every 0 NULL\n", "run", "run every must be a positive integer, got 0"),
    ("create_box 1 box\n", "create_box", "the simulation box is already defined"),
    ("units real\n", "units", "units must come before the simulation box is defined"),
    ("region r2 block/kk 0 1 0 1 0 1\n", "region", "region style block/kk is not supported by mdgpu (block, sphere, "
     "cylinder, prism, plane, cone, ellipsoid, union, intersect)"),
    ("print ${undefined}\n", "print", "substitution for illegal variable undefined"),
    ("variable a equal 1/0\nprint $a\n", "print", "divide by 0 in variable formula '1/0'"),
]


@pytest.mark.parametrize("extra,cmd,reason", ERRORS)
def test_error_messages(tmp_path, extra, cmd, reason):
    path = write(tmp_path, HEAD + extra)
    line = HEAD.count("\n") + extra.count("\n")
    assert script_error(path) == f"{path}:{line}: {cmd}: {reason}"


def test_a_box_too_large_for_neighbour_bins_is_refused(tmp_path):
    """LAMMPS: "Domain too large for neighbor bins"; mdgpu says so at the run's first build."""
    path = write(tmp_path, """
        region box block 0 10 0 1e30 0 10 units box
        create_box 1 box
        create_atoms 1 single 1 1 1 units box
        create_atoms 1 single 3 1 1 units box
        mass 1 1.0
        pair_style lj/cut 2.5
        pair_coeff 1 1 1.0 1.0
        fix 1 all nve
        run 1
        """)
    # refused at set-up, before any allocation (mdgpu/memory.py), with LAMMPS's bin limit
    assert script_error(path) == (f"{path}:10: run: Too many neighbor bins: 7.14e+31 for the box "
                                  "(10 x 1e+30 x 10) and neighbour cutoff 2.8 (LAMMPS's limit 2147483647)")


def test_region_too_large_for_lattice_creation_is_refused(tmp_path):
    path = write(tmp_path, """
        lattice fcc 0.8442
        region box block 0 3 0 1e30 0 3
        create_box 1 box
        create_atoms 1 box
        """)
    # refused from the memory estimate before any allocation (mdgpu/memory.py); the limit is
    # this machine's available memory
    msg = script_error(path)
    assert msg.startswith(f"{path}:5: create_atoms: create_atoms on 1.44e+32 lattice points needs an estimated "
                          "2.62e+22 TiB of memory, more than the "), msg
    assert msg.endswith(" available") and "\n" not in msg, msg


def test_before_box_errors(tmp_path):
    for text, cmd, reason in [
        ("units foo\n", "units", "unknown units style foo"),
        ("atom_style full\n", "atom_style", "atom_style full is not supported by mdgpu (only atomic)"),
        ("boundary p ps p\n", "boundary", "Both sides of boundary must be periodic"),
        ("dimension 4\n", "dimension", "Invalid dimension argument: 4"),
        ("lattice sq 0.8\n", "lattice", "lattice style sq is incompatible with a 3-d simulation"),
        ("lattice hcp2 0.8\n", "lattice", "unknown lattice style hcp2"),
        ("lattice fcc 0.8 triclinic/general\n", "lattice",
         "lattice keyword triclinic/general is not supported by mdgpu"),
        ("mass 1 1.0\n", "mass", "the simulation box is not defined yet (create_box comes first)"),
    ]:
        path = write(tmp_path, text)
        assert script_error(path) == f"{path}:1: {cmd}: {reason}"


def test_missing_input_file(tmp_path):
    res = cli(str(tmp_path / "nope.in"))
    assert res.returncode == 1
    assert res.stderr == f"ERROR: mdgpu: cannot open input script {tmp_path / 'nope.in'}: no such file\n"


def test_dump_onto_the_input_file_is_refused(tmp_cwd):
    path = write(tmp_cwd, HEAD + "dump 1 all atom 1 in.test\n")
    assert script_error(path) == f"{path}:9: dump: dump file in.test is an input file; refusing to overwrite it"
    assert open(path).read() == HEAD + "dump 1 all atom 1 in.test\n"


def test_log_onto_the_input_file_is_refused(tmp_cwd):
    path = write(tmp_cwd, HEAD)
    res = cli(path, "--log", path)
    assert res.returncode == 1
    assert res.stderr == f"ERROR: mdgpu: log file {path} is an input file; refusing to overwrite it\n"
    assert open(path).read() == HEAD
