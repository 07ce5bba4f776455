"""lmp's command line on mdgpu (issue 15): each spelling runs in.lj (20 steps) and writes the
log `mdgpu run` writes, timing lines aside; refusals are one line."""
from __future__ import annotations

import io
import os
import re
import subprocess
import sys

import pytest

from mdgpu import cli

HERE = os.path.dirname(os.path.abspath(__file__))
IN_LJ = os.path.join(HERE, "..", "inputs", "in.lj")
TIMING = re.compile(r"^(mdgpu: numba compiled|Loop time|Performance:|\d+(\.\d+)?% CPU use|(Pair|Neigh|Comm|Output|Modify|Other)\s+\|)")


@pytest.fixture
def short_lj(tmp_cwd):
    text = open(IN_LJ).read()
    text = re.sub(r"(?m)^run\s+\d+", "run 20", text)
    with open("in.lj", "w") as fh:
        fh.write(text)
    return "in.lj"


def _log(path):
    with open(path) as fh:
        return [ln for ln in fh.read().splitlines() if not TIMING.match(ln)]


@pytest.fixture
def reference_log(short_lj):
    assert cli.main(["run", short_lj, "--log", "ref.log", "--screen", "none"]) == 0
    return _log("ref.log")


@pytest.mark.parametrize("argv", [
    ["-in", "in.lj", "-log", "new.log", "-screen", "none"],
    ["-i", "in.lj", "-l", "new.log", "-sc", "none"],
    ["-in", "in.lj", "-log", "new.log", "-screen", "none", "-nocite"],
    ["-in", "in.lj", "-log", "new.log", "-screen", "none", "-sf", "omp", "-pk", "omp", "2"],
    ["-in", "in.lj", "-log", "new.log", "-screen", "none", "-sf", "opt"],
    ["-in", "in.lj", "-log", "new.log", "-screen", "none", "-var", "x", "1", "-v", "y", "1"],
    ["-in", "in.lj", "-log", "new.log", "-screen", "none", "-echo", "log", "-nb"],
    ["-in", "in.lj", "-log", "new.log", "-screen", "screen.txt"],
])
def test_lmp_spellings_write_the_log_of_mdgpu_run(reference_log, argv):
    assert cli.main(argv) == 0
    assert _log("new.log") == reference_log
    if "screen.txt" in argv:
        screen = open("screen.txt").read()
        assert "Loop time of" in screen and "velocity" not in screen  # rows, no echo


def test_default_log_is_log_lammps_and_echo_both_prints_the_input(short_lj, reference_log, capsys):
    assert cli.main(["-in", short_lj, "-echo", "both"]) == 0
    out = capsys.readouterr().out
    assert "velocity        all create 1.44 87287 loop geom" in out
    assert _log("log.lammps") == reference_log
    # -echo screen: the input goes to the screen only, as LAMMPS's
    assert cli.main(["-in", short_lj, "-echo", "screen", "-log", "s.log"]) == 0
    assert "velocity        all create" in capsys.readouterr().out
    assert not any("velocity" in ln for ln in _log("s.log"))


def test_script_from_standard_input(short_lj, reference_log):
    env = dict(os.environ)
    with open(short_lj) as fh:
        proc = subprocess.run([sys.executable, "-m", "mdgpu", "-log", "stdin.log", "-screen", "none"],
                              stdin=fh, capture_output=True, text=True, env=env)
    assert proc.returncode == 0, proc.stderr
    assert _log("stdin.log") == reference_log


def test_help_and_subcommand_help(capsys):
    assert cli.main(["-h"]) == 0
    assert "-in FILE" in capsys.readouterr().out
    for sub in ("validate", "bench", "run"):
        with pytest.raises(SystemExit) as exc:
            cli.main([sub, "--help"])
        assert exc.value.code == 0
        assert "usage: mdgpu" in capsys.readouterr().out


@pytest.mark.parametrize("argv, message", [
    (["-in"], "ERROR: mdgpu: Invalid command-line argument: -in needs a file name"),
    (["-in", "in.lj", "-echo", "loud"], "ERROR: mdgpu: Invalid command-line argument: -echo loud (none, screen, log or both)"),
    (["-in", "in.lj", "-bogus"], "ERROR: mdgpu: Invalid command-line argument: -bogus"),
    (["-in", "in.lj", "-pk", "omp"], "ERROR: mdgpu: Invalid command-line argument: -pk omp needs a thread count"),
    (["-partition", "2x1", "-in", "in.lj"],
     "ERROR: mdgpu: command-line switch -partition is not supported by mdgpu (one process, no MPI partitions)"),
    (["-in", "nothere.lj"], "ERROR: mdgpu: cannot open input script nothere.lj: No such file or directory"),
    (["-in", "in.lj", "-pk", "omp", "999"], "ERROR: mdgpu: 999 threads asked for, but numba allows at most"),
])
def test_refusals_are_one_line(short_lj, capsys, argv, message):
    assert cli.main(argv) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith(message) and "\n" not in err


def test_cuda_without_a_gpu_is_one_line(short_lj, capsys):
    if os.environ.get("NUMBA_ENABLE_CUDASIM") == "1":
        pytest.skip("the simulator stands in for a GPU")
    from mdgpu.backends import cuda_available
    if cuda_available():
        pytest.skip("a GPU is present")
    assert cli.main(["-in", short_lj, "-sf", "gpu", "-log", "none"]) == 1
    assert capsys.readouterr().err.strip() == ("ERROR: mdgpu: backend cuda: no usable GPU here (numba.cuda found no "
                                               "CUDA driver or device); use the cpu backend")


def test_closed_pipe_ends_quietly(short_lj):
    proc = subprocess.Popen([sys.executable, "-m", "mdgpu", "-in", short_lj, "-echo", "screen", "-log", "p.log"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.readline()
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait() == 141 and "Traceback" not in err
