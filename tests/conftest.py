import os
import textwrap

import numpy as np
import pytest

import mdgpu
from mdgpu.lammps_engine import new_lammps

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
INPUTS = os.path.join(ROOT, "inputs")
TEST_INPUTS = os.path.join(ROOT, "tests", "inputs")


def write(tmp_path, text, name="in.test"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return str(p)


def lammps_run(text, log=None):
    """Run script text in LAMMPS; returns the instance (caller reads what it needs)."""
    lmp = new_lammps(log=log)
    lmp.commands_string(textwrap.dedent(text))
    return lmp


def lammps_by_id(lmp, name):
    n = lmp.extract_setting("nlocal")
    ids = lmp.numpy.extract_atom("id")[:n].copy()
    arr = lmp.numpy.extract_atom(name)[:n].copy()
    return arr[np.argsort(ids)]


def script_error(path):
    """The one-line MdgpuError that loading the script at ``path`` raises (the test fails if it loads)."""
    with pytest.raises(mdgpu.MdgpuError) as err:
        mdgpu.Simulation.from_lammps(path, backend="cpu")
    return str(err.value)


def mdgpu_run(tmp_path, text, backend="cpu", **kw):
    return mdgpu.Simulation.from_lammps(write(tmp_path, text), backend=backend, **kw)


@pytest.fixture
def tmp_cwd(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path


def pytest_collection_modifyitems(config, items):
    """MDGPU_TEST_SHARD=i/n keeps every n-th test from the i-th (0-based): the CUDA-simulator
    cases run in two processes at once (the simulator is single-threaded Python)."""
    shard = os.environ.get("MDGPU_TEST_SHARD")
    if not shard:
        # The longest tests first, so that under pytest-xdist each starts on its own core at once
        # instead of one of them starting last and keeping the whole run waiting.
        items.sort(key=lambda it: 0 if it.get_closest_marker("long_first") else 1)
        return
    i, n = (int(v) for v in shard.split("/"))
    keep = [it for k, it in enumerate(items) if k % n == i]
    config.hook.pytest_deselected(items=[it for k, it in enumerate(items) if k % n != i])
    items[:] = keep

