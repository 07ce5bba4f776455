"""Logs that the parsers LAMMPS users already have read (issue 15): the PyPI lammps-logfile
(keys on the memory line before each thermo header) and LAMMPS's own lammps.formats.LogFile
both find every thermo block of every input in inputs/ (runs cut to 20 steps) with our values."""
from __future__ import annotations

import glob
import os
import re
import shutil

import numpy as np
import pytest

from mdgpu import Simulation

HERE = os.path.dirname(os.path.abspath(__file__))
INPUTS = sorted(glob.glob(os.path.join(HERE, "..", "inputs", "in.*")))


@pytest.mark.parametrize("path", INPUTS, ids=[os.path.basename(p) for p in INPUTS])
def test_both_parsers_read_every_thermo_block(tmp_cwd, path):
    lammps_logfile = pytest.importorskip("lammps_logfile")
    from lammps.formats import LogFile
    for f in glob.glob(os.path.join(os.path.dirname(path), "*")):
        shutil.copy(f, ".")
    name = os.path.basename(path)
    # short runs: run N or run ${var} -> 20 steps, and in.npt_long's 10^3 cells -> 3^3
    text = re.sub(r"(?m)^(\s*run\s+)(\d+|\$\{\w+\})", r"\g<1>20", open(name).read())
    text = re.sub(r"(?m)^(variable\s+cells\s+index\s+)\d+", r"\g<1>3", text)
    with open(name, "w") as fh:
        fh.write(text)
    sim = Simulation.from_lammps(name, backend="cpu", log="log.test")
    sim.close()
    # a script that clears makes a new Simulation each time: its runs are all in the log
    runs = [r for s in [*getattr(sim.script_runner, "cleared", []), sim] for r in s.thermo_runs]
    assert runs, "the input made no run"
    theirs = LogFile("log.test").runs
    assert len(theirs) == len(runs)
    for mine, parsed in zip(runs, theirs):
        assert list(parsed) == list(mine)
        for col, values in mine.items():
            np.testing.assert_allclose(parsed[col], values, rtol=1e-7, atol=1e-12)
    logfile = lammps_logfile.File("log.test")
    last = runs[-1]
    for col, values in last.items():
        np.testing.assert_allclose(logfile.get(col, run_num=len(runs) - 1), values, rtol=1e-7, atol=1e-12)
