"""Nothing lost, nothing silent (issue 16): signals, write failures, input protection,
append after close, atomic write_data, a corrupt numba cache, internal errors.

Where an exit status or a signal matters the case runs ``python -m mdgpu`` in a subprocess."""
import glob
import os
import re
import resource
import signal
import subprocess
import sys
import time
import warnings

import numpy as np
import pytest

import mdgpu
from conftest import script_error, write

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ENV = dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""))

BOX = """units lj
lattice fcc 0.8442
region box block 0 3 0 3 0 3
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.0 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0
fix 1 all nve
"""
NATOMS = 108


def mdgpu_cli(args, cwd, **kw):
    return subprocess.run([sys.executable, "-m", "mdgpu", *args], cwd=cwd, env=ENV, capture_output=True,
                          text=True, timeout=600, **kw)


def _wait_for_rows(path, proc, rows, timeout=300):
    t0 = time.time()
    pattern = re.compile(rf"(?m)^\s+{rows}\s")
    while time.time() - t0 < timeout:
        if proc.poll() is not None:
            raise AssertionError(f"mdgpu ended before the signal: {proc.stderr.read()}")
        if os.path.exists(path) and pattern.search(open(path).read()):
            return
        time.sleep(0.2)
    raise AssertionError("no thermo rows appeared")


def _dump_steps(path):
    import MDAnalysis as mda
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        u = mda.Universe(path, format="LAMMPSDUMP")
        steps = [int(ts.data["step"]) for ts in u.trajectory]
        assert all(ts.n_atoms == NATOMS for ts in u.trajectory)
    return steps


def _dcd_frames(topology, path):
    import MDAnalysis as mda
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        u = mda.Universe(topology, path, topology_format="LAMMPSDUMP", format="DCD")
        return len(u.trajectory)


@pytest.mark.parametrize("sig, code, words, flush", [
    (signal.SIGINT, 130, "interrupted by SIGINT", "yes"),
    (signal.SIGTERM, 143, "terminated by SIGTERM", "no"),
    (signal.SIGHUP, 129, "terminated by SIGHUP", "no"),
])
def test_signal_during_a_run_keeps_every_row_and_frame(tmp_path, sig, code, words, flush):
    from lammps.formats import LogFile
    text = BOX + f"thermo 1\nthermo_modify flush {flush}\ndump 1 all atom 1 x.dump\ndump 2 all dcd 1 x.dcd\nrun 100000\n"
    path = write(tmp_path, text, "in.sig")
    # The screen goes to stdout: the progress bar (stderr) is on while the signal comes.
    proc = subprocess.Popen([sys.executable, "-m", "mdgpu", "run", "in.sig", "--log", "s.log", "--backend", "cpu"],
                            cwd=tmp_path, env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        _wait_for_rows(tmp_path / "s.log", proc, 150)
        proc.send_signal(sig)
        rc = proc.wait(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    err = proc.stderr.read()
    assert rc == code
    assert "Traceback" not in err
    assert "step/s" in err  # the progress bar was on the screen
    last = err.splitlines()[-1].split("\r")[-1]  # the bar is cleared: ERROR starts the line
    m = re.fullmatch(rf"ERROR: {re.escape(path.split(os.sep)[-1])}:\d+: run: {words} at step (\d+)", last)
    assert m, err
    step = int(m.group(1))
    assert step >= 150
    log = LogFile(str(tmp_path / "s.log"))
    assert len(log.runs) == 1
    rows = [int(s) for s in log.runs[0]["Step"]]
    assert rows[:step + 1] == list(range(step + 1))
    assert log.errors[-1].strip() == last
    frames = _dump_steps(str(tmp_path / "x.dump"))
    assert frames[:step + 1] == list(range(step + 1)) and len(frames) <= step + 2
    # The signal may come between the two dumps of one step: both hold every frame up to it.
    assert step + 1 <= _dcd_frames(str(tmp_path / "x.dump"), str(tmp_path / "x.dcd")) <= step + 2


def test_kill_9_with_flush_yes_keeps_every_row_of_the_dumped_steps(tmp_path):
    write(tmp_path, BOX + "thermo 1\nthermo_modify flush yes\ndump 1 all atom 1 x.dump\nrun 100000\n", "in.k")
    proc = subprocess.Popen([sys.executable, "-m", "mdgpu", "run", "in.k", "--log", "k.log", "--screen", "none",
                             "--backend", "cpu"], cwd=tmp_path, env=ENV, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)
    try:
        _wait_for_rows(tmp_path / "k.log", proc, 50)
        proc.kill()
        proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    text = (tmp_path / "x.dump").read_text()
    last_frame = int(text.split("ITEM: TIMESTEP\n")[-1].split("\n")[0])
    rows = [int(m) for m in re.findall(r"(?m)^\s+(\d+)\s+\S+\s+\S+\s+\S+\s+\S+\s+\S+\s*$", (tmp_path / "k.log").read_text())]
    # Each step prints its row before it writes its frame: flushed rows cover every frame.
    assert rows[:last_frame + 1] == list(range(last_frame + 1))


def _limit_file_size(nbytes):
    def apply():
        resource.setrlimit(resource.RLIMIT_FSIZE, (nbytes, nbytes))
    return apply


def test_file_size_limit_during_a_dump_is_one_line_and_keeps_whole_frames(tmp_path):
    write(tmp_path, BOX + "thermo 10\ndump 1 all atom 1 x.dump\nrun 200\n", "in.big")
    res = mdgpu_cli(["run", "in.big", "--log", "b.log", "--screen", "none", "--backend", "cpu"], tmp_path,
                    preexec_fn=_limit_file_size(40000))
    assert res.returncode == 1
    assert res.stderr == "ERROR: in.big:13: run: cannot write dump file x.dump: File too large\n"
    frames = _dump_steps(str(tmp_path / "x.dump"))
    assert frames == list(range(len(frames))) and len(frames) >= 5
    assert (tmp_path / "b.log").read_text().endswith(res.stderr)


def test_file_size_limit_in_write_data_leaves_the_old_file(tmp_path):
    old = "an older data file, not read by the script\n"
    (tmp_path / "out.data").write_text(old)
    write(tmp_path, BOX + "run 0\nwrite_data out.data\n", "in.wd")
    res = mdgpu_cli(["run", "in.wd", "--log", "none", "--screen", "none", "--backend", "cpu"], tmp_path,
                    preexec_fn=_limit_file_size(4000))
    assert res.returncode == 1
    assert res.stderr == "ERROR: in.wd:12: write_data: cannot write data file out.data: File too large\n"
    assert (tmp_path / "out.data").read_text() == old
    assert sorted(os.listdir(tmp_path)) == ["in.wd", "out.data"]  # no temporary file left


def test_write_data_on_a_full_disk_keeps_the_old_file(tmp_cwd, monkeypatch):
    from mdgpu.lammps import data_file
    sim = mdgpu.Simulation.from_string(BOX + "run 0\nwrite_data a.data\n", backend="cpu")
    before = (tmp_cwd / "a.data").read_text()

    def full(fd):
        raise OSError(28, "No space left on device")
    sim.command("velocity all create 2.0 4928459")
    with monkeypatch.context() as mp:
        mp.setattr(data_file.os, "fsync", full)
        with pytest.raises(mdgpu.MdgpuError) as err:
            sim.command("write_data a.data")
    assert str(err.value) == "<command>:1: write_data: cannot write data file a.data: No space left on device"
    assert (tmp_cwd / "a.data").read_text() == before
    assert sorted(os.listdir(tmp_cwd)) == ["a.data"]
    sim.command("write_data a.data")  # and when the disk has room, the new one replaces it
    assert (tmp_cwd / "a.data").read_text() != before


DATA = """LAMMPS data file

2 atoms
1 atom types

0 5 xlo xhi
0 5 ylo yhi
0 5 zlo zhi

Masses

1 1.0

Atoms # atomic

1 1 1.0 1.0 1.0
2 1 2.2 1.0 1.0
"""


def _inputs(tmp):
    (tmp / "a.data").write_text(DATA)
    (tmp / "b.data").write_text(DATA)
    (tmp / "setup.in").write_text("units lj\nread_data a.data\n")
    return {p: (tmp / p).read_text() for p in ("a.data", "b.data", "setup.in")}


PAIR = "pair_style lj/cut 2.5\npair_coeff 1 1 1.0 1.0\n"


@pytest.mark.parametrize("text, line, cmd, reason", [
    ("include setup.in\nlog setup.in\n", 2, "log", "log file setup.in is an input file; refusing to overwrite it"),
    ("include setup.in\nlog a.data append\n", 2, "log", "log file a.data is an input file; refusing to overwrite it"),
    ("include setup.in\ndump 1 all atom 1 a.data\n", 2, "dump",
     "dump file a.data is an input file; refusing to overwrite it"),
    ("include setup.in\ndump 1 all atom 1 setup.in\n", 2, "dump",
     "dump file setup.in is an input file; refusing to overwrite it"),
    ("include setup.in\nwrite_data a.data\n", 2, "write_data",
     "data file a.data is an input file; refusing to overwrite it"),
    ("include setup.in\nclear\nread_data b.data\nwrite_data a.data\n", 4, "write_data",
     "data file a.data is an input file; refusing to overwrite it"),
    ("include setup.in\nclear\nread_data b.data\ndump 1 all atom 1 a.data\n", 4, "dump",
     "dump file a.data is an input file; refusing to overwrite it"),
    ("include setup.in\nclear\nlog setup.in\n", 3, "log", "log file setup.in is an input file; refusing to overwrite it"),
    ("include setup.in\nfix 2 all print 10 \"hi\" file a.data\n", 2, "fix",
     "fix print file a.data is an input file; refusing to overwrite it"),
    ("include setup.in\nfix 3 all ave/time 1 1 1 c_thermo_temp file setup.in\n", 2, "fix",
     "fix ave/time file setup.in is an input file; refusing to overwrite it"),
])
def test_outputs_never_overwrite_a_file_the_script_read(tmp_cwd, text, line, cmd, reason):
    before = _inputs(tmp_cwd)
    path = write(tmp_cwd, text, "in.p")
    assert script_error(path) == f"{path}:{line}: {cmd}: {reason}"
    assert {p: (tmp_cwd / p).read_text() for p in before} == before


@pytest.mark.parametrize("target", ["setup.in", "a.data"])
def test_log_option_never_truncates_a_file_the_script_will_read(tmp_cwd, target):
    before = _inputs(tmp_cwd)
    write(tmp_cwd, "include setup.in\n" + PAIR + "run 0\n", "in.p")
    res = mdgpu_cli(["run", "in.p", "--log", target, "--backend", "cpu"], tmp_cwd)
    assert res.returncode == 1
    assert res.stderr == f"ERROR: mdgpu: log file {target} is an input file; refusing to overwrite it\n"
    assert {p: (tmp_cwd / p).read_text() for p in before} == before


def test_run_after_close_appends_to_log_and_dumps(tmp_cwd):
    from lammps.formats import LogFile
    text = BOX + "thermo 10\ndump 1 all atom 10 x.dump\ndump 2 all dcd 10 x.dcd\nrun 50\n"
    sim = mdgpu.Simulation.from_string(text, backend="cpu", log="a.log")
    sim.close()
    assert _dump_steps("x.dump") == [0, 10, 20, 30, 40, 50]
    sim.run(50)
    sim.close()
    assert _dump_steps("x.dump") == list(range(0, 101, 10))
    assert _dcd_frames("x.dump", "x.dcd") == 11
    runs = LogFile("a.log").runs
    assert [list(map(int, r["Step"])) for r in runs] == [list(range(0, 51, 10)), list(range(50, 101, 10))]


def test_binary_and_undecodable_inputs_are_one_line(tmp_cwd):
    (tmp_cwd / "bin.in").write_bytes(b"units lj\n\x00\x01\x02")
    assert script_error(str(tmp_cwd / "bin.in")) == f"cannot read input script {tmp_cwd / 'bin.in'}: it is a binary file, not text"
    (tmp_cwd / "bin.data").write_bytes(b"LAMMPS\n\x00\x00")
    path = write(tmp_cwd, "units lj\nread_data bin.data\n", "in.d")
    assert script_error(path) == f"{path}:2: read_data: cannot read data file bin.data: it is a binary file, not text"
    path = write(tmp_cwd, "units lj\ninclude bin.in\n", "in.i")
    assert script_error(path) == f"{path}:2: include: cannot read input script bin.in: it is a binary file, not text"
    os.mkdir(tmp_cwd / "adir")
    path = write(tmp_cwd, "units lj\ninclude adir\n", "in.dir")
    assert script_error(path) == f"{path}:2: include: cannot open input script adir: Is a directory"
    # Latin-1 in a comment is no reason to refuse a script LAMMPS runs.
    (tmp_cwd / "lat.in").write_bytes(b"units lj # caf\xe9\nprint \"ok\"\n")
    mdgpu.Simulation.from_lammps(str(tmp_cwd / "lat.in"), backend="cpu")


def test_directory_as_input_on_the_command_line(tmp_path):
    os.mkdir(tmp_path / "d")
    res = mdgpu_cli(["run", "d", "--log", "none"], tmp_path)
    assert (res.returncode, res.stderr) == (1, "ERROR: mdgpu: cannot open input script d: is a directory\n")
    res = mdgpu_cli(["-in", "d", "-log", "none"], tmp_path)
    assert (res.returncode, res.stderr) == (1, "ERROR: mdgpu: cannot open input script d: Is a directory\n")


def test_internal_error_is_one_line_with_the_traceback_in_a_file(tmp_path):
    write(tmp_path, BOX + "thermo 5\nrun 10\n", "in.ie")
    code = ("import sys, mdgpu.lammps.commands.run as r\n"
            "def boom(self, args):\n    raise KeyError('boom')\n"
            "r.RunCommands.cmd_run = boom\n"
            "from mdgpu.cli import main\nsys.exit(main(['run', 'in.ie', '--log', 'ie.log', '--backend', 'cpu']))\n")
    res = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=ENV, capture_output=True, text=True,
                         timeout=600)
    assert res.returncode == 1
    crash = tmp_path / f"mdgpu-crash-{_pid_of(res.stderr)}.txt"
    assert res.stderr == f"ERROR: internal error (KeyError: 'boom'); please report it with {crash}\n"
    assert "Traceback" not in res.stdout
    report = crash.read_text()
    assert report.startswith("Traceback") and "in boom" in report and report.endswith("KeyError: 'boom'\n")
    assert (tmp_path / "ie.log").read_text().endswith(res.stderr)


def _pid_of(err):
    m = re.search(r"mdgpu-crash-(\d+)\.txt", err)
    assert m, err
    return m.group(1)


CACHE_PROBE = ("import numpy as np, mdgpu\n"
               "from mdgpu.lammps import random_park\n"
               "print(repr(random_park.random_triples_sequence(4, 12345, True, 0).sum()))\n")


def test_corrupt_numba_cache_entry_is_rebuilt(tmp_path):
    env = dict(ENV, NUMBA_CACHE_DIR=str(tmp_path / "cache"))

    def probe():
        return subprocess.run([sys.executable, "-c", CACHE_PROBE], env=env, capture_output=True, text=True,
                              timeout=600)
    first = probe()
    assert first.returncode == 0, first.stderr
    entries = glob.glob(str(tmp_path / "cache" / "**" / "random_park._triples_sequence-*.nbi"), recursive=True)
    assert len(entries) == 1
    for kind in ("nbi", "nbc"):
        for f in glob.glob(str(tmp_path / "cache" / "**" / f"random_park.*.{kind}"), recursive=True):
            with open(f, "r+b") as fh:
                fh.truncate(7)
        res = probe()
        assert res.returncode == 0, res.stderr
        assert res.stdout == first.stdout
        warned = [ln for ln in res.stderr.splitlines() if ln.startswith("WARNING: numba cache entry")]
        assert any("random_park._triples_sequence" in ln and "discarded, the kernel is compiled again" in ln
                   for ln in warned), res.stderr
        again = probe()  # rebuilt: the next process loads it without a word
        assert again.returncode == 0 and again.stdout == first.stdout
        assert "WARNING" not in again.stderr


def test_thermo_modify_flush_yes_reaches_the_log_before_the_run_ends(tmp_cwd):
    rows = []

    def peek(sim):
        rows.append(len(re.findall(r"(?m)^\s+\d+\s+-?\d", open("f.log").read())))
    mdgpu.Simulation.from_string(BOX + "thermo 1\nthermo_modify flush yes\n", backend="cpu", log="f.log") \
        .run(5, every=1, callback=peek)
    assert rows == [1, 2, 3, 4, 5, 6]
    assert np.all(np.diff(rows) == 1)


def test_error_of_a_command_from_python_is_in_the_log_once(tmp_cwd):
    sim = mdgpu.Simulation.from_string(BOX, backend="cpu", log="py.log")
    with pytest.raises(mdgpu.MdgpuError) as err:
        sim.command("timestep -1")
    sim.close()
    lines = (tmp_cwd / "py.log").read_text().splitlines()
    assert [ln for ln in lines if ln.startswith("ERROR")] == [f"ERROR: {err.value}"]
    assert lines[-1] == f"ERROR: {err.value}"


def test_errors_from_a_script_keep_their_kind(tmp_cwd):
    from mdgpu.errors import InputError, OutputError, PhysicsError
    _inputs(tmp_cwd)
    path = write(tmp_cwd, "include setup.in\nwrite_data a.data\n", "in.k")
    with pytest.raises(OutputError) as err:
        mdgpu.Simulation.from_lammps(path, backend="cpu")
    assert isinstance(err.value, InputError) and err.value.line == 2 and err.value.command == "write_data"
    path = write(tmp_cwd, "include setup.in\ncreate_atoms 1 single 1.0 1.0 1.0 units box\n" + PAIR + "run 1\n", "in.o")
    with pytest.raises(PhysicsError) as err:
        mdgpu.Simulation.from_lammps(path, backend="cpu")
    assert str(err.value) == (f"{path}:5: run: atoms 1 and 3 are at the same position (1, 1, 1): "
                              "the pair force is infinite")


def test_a_read_restart_file_is_protected(tmp_cwd):
    mdgpu.Simulation.from_string(BOX + "run 0\nwrite_restart r.rst\n", backend="cpu")
    before = (tmp_cwd / "r.rst").read_bytes()
    for line in ("write_data r.rst", "write_restart r.rst", "dump 1 all atom 1 r.rst", "log r.rst"):
        path = write(tmp_cwd, f"read_restart r.rst\n{line}\n", "in.r")
        cmd, what = line.split()[0], {"write_data": "data", "write_restart": "restart", "dump": "dump", "log": "log"}
        assert script_error(path) == f"{path}:2: {cmd}: {what[cmd]} file r.rst is an input file; refusing to overwrite it"
        assert (tmp_cwd / "r.rst").read_bytes() == before
