"""Restart files (mdgpu.restart, write_restart / read_restart / restart): the Python path
continues bit for bit, scripts follow LAMMPS's rules, writes are atomic, refusals are one line."""
import glob
import io
import json
import os
import signal
import subprocess
import sys
import time
import zipfile

import numpy as np
import pytest

import mdgpu
from mdgpu import Simulation
from conftest import ROOT, lammps_run, mdgpu_run, script_error, write
from test_lammps_agreement import _thermo_rows

SETUP = """units lj
lattice fcc 0.8442
region box block 0 {n} 0 {n} 0 {n}
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.44 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
neighbor 0.3 bin
neigh_modify every 1 delay 0 check yes
"""
FIXES = {
    "nve": "fix 1 all nve\n",
    "nvt": "fix 1 all nvt temp 1.0 1.0 0.5\n",
    "langevin": "fix 1 all nve\nfix 2 all langevin 1.0 1.0 1.0 48279\n",
}


def _text(fixes, n=3):
    return SETUP.format(n=n) + "thermo 10\n" + FIXES[fixes]


@pytest.mark.parametrize("backend", ["cpu", "reference"])
@pytest.mark.parametrize("fixes", sorted(FIXES))
def test_save_load_continues_bitwise(tmp_path, backend, fixes):
    """Saved at step 40 (mid-schedule: the list was built at step 35), loaded in a new
    Simulation and run 60 more: the same bits as one uninterrupted 100-step run, velocities,
    the thermostat chain and langevin's RanMars stream included."""
    n = 3 if backend == "cpu" else 2
    whole = Simulation.from_string(_text(fixes, n), backend=backend).run(100)
    first = Simulation.from_string(_text(fixes, n), backend=backend).run(40)
    path = tmp_path / "s.restart"
    first.save(path)
    resumed = Simulation.load(path, backend=backend)
    assert resumed.step == 40 and [f.style for f in resumed.fixes] == [f.style for f in first.fixes]
    resumed.run(60)
    assert np.array_equal(resumed.positions, whole.positions)
    assert np.array_equal(resumed.velocities, whole.velocities)
    # The rows of the resumed run are the uninterrupted run's from step 40 on.
    k = list(whole.thermo["Step"]).index(40)
    for col in ("Temp", "E_pair", "Press"):
        assert np.array_equal(resumed.thermo[col], whole.thermo[col][k:])


def test_save_between_runs_then_load_keeps_settings(tmp_path):
    """What the file restores: step, elapsed time across a timestep change, units, groups,
    masses, pair coefficients, neighbour and thermo settings, LAMMPS's storage order."""
    sim = Simulation.from_string(_text("nve", 2) + "run 20\ntimestep 0.004\nrun 10\n"
                                 "group low id <= 5\nneighbor 0.4 bin\nthermo 7\n", backend="cpu")
    sim.save(tmp_path / "a.restart")
    back = Simulation.load(tmp_path / "a.restart", backend="reference")
    assert (back.step, back.dt, back.time) == (sim.step, sim.dt, sim.time)
    assert back.groups.names == sim.groups.names and np.array_equal(back.state.mask, sim.state.mask)
    assert np.array_equal(back.state.ids, sim.state.ids) and np.array_equal(back.state.image, sim.state.image)
    assert back.neighbor.skin == 0.4 and back.thermo_settings.every == 7
    assert np.array_equal(back.pair.tables().coeff, sim.pair.tables().coeff)
    assert np.array_equal(back.order_tracker.ids, sim.order_tracker.ids)


def _wait_for(pattern, proc, limit=300.0):
    t0 = time.time()
    while time.time() - t0 < limit:
        found = [p for p in glob.glob(pattern) if not os.path.basename(p).startswith(".")]
        if found:
            return found
        if proc.poll() is not None:
            raise AssertionError(f"the run ended before a restart file appeared: {proc.stderr.read()}")
        time.sleep(0.005)
    raise AssertionError("no restart file appeared")


@pytest.mark.parametrize("fixes", sorted(FIXES))
def test_kill_9_then_read_restart(tmp_cwd, fixes):
    """Acceptance 3: a long run writing ``restart 50`` is killed with SIGKILL right after a
    restart file appears; a second script reads it, re-specifies neighbour settings, thermo
    and fixes and runs on. nve and nvt (the chain restored by ID and style, same settings)
    are bitwise the uninterrupted run; langevin re-seeds from its command (LAMMPS's rule):
    the first row is the uninterrupted one, the trajectory after it is a different one."""
    first = write(tmp_cwd, _text(fixes).replace("thermo 10", "thermo 50") + "restart 50 tmp.restart\nrun 1000000\n",
                  "in.first")
    env = dict(os.environ, PYTHONPATH=ROOT)
    proc = subprocess.Popen([sys.executable, "-m", "mdgpu", "run", first, "--backend", "cpu", "--screen", "none",
                             "--log", "none"], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait_for("tmp.restart.*", proc)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == -signal.SIGKILL
    # No partial file: every restart file left reads back (the killed write is a dot-file).
    steps = []
    for name in glob.glob("tmp.restart.*"):
        header, _ = mdgpu.restart.read(name)
        steps.append(header["step"])
        assert name == f"tmp.restart.{header['step']}"
    s = max(steps)
    again = ("read_restart tmp.restart.*\nneighbor 0.3 bin\nneigh_modify every 1 delay 0 check yes\n"
             f"thermo 50\n{FIXES[fixes]}run 200\n")
    resumed = Simulation.from_string(again, backend="cpu")
    assert resumed.step == s + 200
    whole = Simulation.from_string(_text(fixes).replace("thermo 10", "thermo 50") + f"run {s + 200}\n",
                                   backend="cpu")
    k = list(whole.thermo["Step"]).index(s)
    for col in ("Temp", "E_pair", "Press"):
        assert resumed.thermo[col][0] == whole.thermo[col][k]
    # The bitwise path from the same file written by the killed run: Simulation.load keeps the
    # fixes as they were (langevin's random stream included) and continues exactly.
    loaded = Simulation.load(f"tmp.restart.{s}", backend="cpu")
    loaded.run(200)
    assert np.array_equal(loaded.positions, whole.positions)
    assert np.array_equal(loaded.velocities, whole.velocities)
    if fixes == "langevin":
        assert not np.array_equal(resumed.positions, whole.positions)
        assert abs(resumed.thermo["Temp"][-1] - 1.0) < 0.3
        return
    assert np.array_equal(resumed.positions, whole.positions)
    assert np.array_equal(resumed.velocities, whole.velocities)
    for col in ("Temp", "E_pair", "Press"):
        assert np.array_equal(resumed.thermo[col], whole.thermo[col][k:])


def test_failed_write_leaves_old_file(tmp_path, monkeypatch):
    """A write that fails halfway (the third array raises) leaves the previous file whole and
    no temporary file behind."""
    sim = Simulation.from_string(_text("nve", 2) + "run 10\n", backend="cpu")
    path = tmp_path / "keep.restart"
    sim.save(path)
    before = path.read_bytes()
    sim.run(10)
    real = np.lib.format.write_array
    calls = []

    def failing(fp, arr, **kw):
        calls.append(1)
        if len(calls) == 3:
            raise OSError(28, "No space left on device")
        return real(fp, arr, **kw)

    monkeypatch.setattr(np.lib.format, "write_array", failing)
    with pytest.raises(mdgpu.MdgpuError, match="cannot write restart file .*No space left on device"):
        sim.save(path)
    monkeypatch.undo()
    assert path.read_bytes() == before
    assert mdgpu.restart.read(path)[0]["step"] == 10
    assert sorted(os.listdir(tmp_path)) == ["keep.restart"]


def test_refusals(tmp_path):
    ok = tmp_path / "ok.restart"
    Simulation.from_string(_text("nve", 2) + "run 0\n", backend="cpu").save(ok)
    assert script_error(write(tmp_path, _text("nve", 2) + f"read_restart {ok}\n")).endswith(
        "read_restart: Cannot read_restart after simulation box is defined")
    other = tmp_path / "data.txt"
    other.write_text("LAMMPS data file\n")
    assert script_error(write(tmp_path, f"read_restart {other}\n")).endswith(
        f"read_restart: {other} is not an mdgpu restart file")
    # A zip that is not ours, and one of a newer version of our format.
    foreign = tmp_path / "foreign.zip"
    with zipfile.ZipFile(foreign, "w") as zf:
        zf.writestr("header.json", json.dumps({"format": "something-else", "version": 1}))
    assert script_error(write(tmp_path, f"read_restart {foreign}\n")).endswith(f"{foreign} is not an mdgpu restart file")
    newer = tmp_path / "newer.restart"
    with zipfile.ZipFile(ok) as src, zipfile.ZipFile(newer, "w") as dst:
        for info in src.infolist():
            data = src.read(info)
            if info.filename == "header.json":
                head = json.loads(data)
                head["version"] = 99
                data = json.dumps(head).encode()
            dst.writestr(info.filename, data)
    assert script_error(write(tmp_path, f"read_restart {newer}\n")).endswith(
        f"read_restart: restart file {newer} has format version 99; this mdgpu reads versions up to 1")
    base = _text("nve", 2)
    assert script_error(write(tmp_path, base + "restart -5 f.restart\n")).endswith(
        "restart: restart interval must not be negative, got -5")
    assert script_error(write(tmp_path, base + "restart 10\n")).endswith(
        "restart: Illegal restart command: restart N FILE [FILE2]")
    assert "restart interval" in script_error(write(tmp_path, base + "restart 1.5 f.restart\n"))
    assert script_error(write(tmp_path, base + "restart 10 f.% \n")).endswith(
        "restart: restart with % (one file per processor) is not supported by mdgpu")
    assert script_error(write(tmp_path, "read_restart nowhere.restart\n")).endswith(
        "read_restart: cannot open restart file nowhere.restart: No such file or directory")


def test_restart_files_named_as_lammps(tmp_cwd):
    """``restart N root``: root.STEP (or * replaced); two names alternate; never the first
    step of a run; a later single-name ``restart`` replaces the earlier one (LAMMPS keeps one
    of each mode); ``restart 0`` stops both."""
    Simulation.from_string(_text("nve", 2) + "restart 10 a.restart\nrun 20\nrestart 15 b1 b2\n"
                           "restart 20 c.*.rst\nrun 30\nrestart 0\nrun 30\n", backend="cpu")
    names = sorted(p for p in os.listdir(".") if not p.startswith("in."))
    assert names == ["a.restart.10", "a.restart.20", "b1", "b2", "c.40.rst"]
    assert mdgpu.restart.read("b1")[0]["step"] == 30 and mdgpu.restart.read("b2")[0]["step"] == 45


def test_first_row_after_read_restart_equals_lammps(tmp_path):
    """The same input in LAMMPS and mdgpu: write_restart after 100 steps, clear, read_restart,
    re-specified fix, run 50: LAMMPS's rows and ours agree character for character, and the
    row after read_restart is the one written before it."""
    rst = tmp_path / "lj.restart"
    text = (SETUP.format(n=3) + "thermo 50\nfix 1 all nve\nrun 100\nwrite_restart {rst}\nclear\n"
            "read_restart {rst}\nneighbor 0.3 bin\nneigh_modify every 1 delay 0 check yes\nthermo 50\n"
            "fix 1 all nve\nrun 50\n")
    lmp_log = str(tmp_path / "log.lammps")
    lammps_run(text.format(rst=str(rst) + ".lmp"), log=lmp_log).close()
    ours = tmp_path / "log.mdgpu"
    mdgpu_run(tmp_path, text.format(rst=rst), log=str(ours)).close()
    theirs_rows = [r for r in _thermo_rows(open(lmp_log).read()) if not r.lstrip().startswith("Step")]
    our_rows = [r for r in _thermo_rows(ours.read_text()) if not r.lstrip().startswith("Step")]
    assert our_rows == theirs_rows
    assert our_rows[2] == our_rows[3]  # step 100 before write_restart and after read_restart


HERE = os.path.dirname(os.path.abspath(__file__))


