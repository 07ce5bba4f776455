import os
import textwrap

import numpy as np
import pytest

import mdgpu
from mdgpu.lammps_engine import new_lammps

if os.environ.get("NUMBA_ENABLE_CUDASIM") == "1":
    import sim_fast  # tests/sim_fast.py: the simulator's blocks without thread start-up and polling

    sim_fast.install()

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
        # The test that waits for the CUDA-simulator cases goes last (they run in the
        # background from the end of collection: pytest_collection_finish).
        items.sort(key=lambda it: 1 if it.get_closest_marker("cudasim") else 0)
        return
    i, n = (int(v) for v in shard.split("/"))
    keep = [it for k, it in enumerate(items) if k % n == i]
    config.hook.pytest_deselected(items=[it for k, it in enumerate(items) if k % n != i])
    items[:] = keep



def pytest_collection_finish(session):
    """The CUDA-simulator cases start in the background once the selection is final
    (tests/simulator_runner.py), so they run beside the rest of the suite."""
    if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1" and os.environ.get("MDGPU_TEST_SHARD") is None \
            and any(it.get_closest_marker("cudasim") for it in session.items):
        import simulator_runner
        simulator_runner.start()
