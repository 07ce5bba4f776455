"""cuda backend's per-atom energy and virial under the CUDA simulator, against the cpu backend
(run by test_peratom.py in a subprocess with NUMBA_ENABLE_CUDASIM=1). Tiny systems: the
simulator runs each thread as Python."""
import os
import sys

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

sys.path.insert(0, os.path.dirname(__file__))
from lj_systems import copy_state, lj_params, make_state, random_gas  # noqa: E402

from mdgpu.backends import make_backend  # noqa: E402
from mdgpu.backends.cuda import CUDABackend  # noqa: E402


def peratom_by_id(be, st, pair):
    st = copy_state(st)
    st.f = np.zeros_like(st.x)
    be.attach(st, pair.tables(), 0.3)
    be.build_neighbors(st)
    r = be.compute_forces(st, False, False, peratom=True)
    be.sync_to_host(st)  # cuda: storage order of the device (it may have reordered)
    order = np.argsort(st.ids)
    return r.eatom[order], r.vatom[order]


@pytest.mark.parametrize("path", ["list", "cells"])
def test_eatom_vatom_equal_cpu(path):
    """60 atoms, two types, a box of 5.2 x 5.6 x 4.9 (images within the cutoff on every side)."""
    rng = np.random.default_rng(11)
    L = np.array([5.2, 5.6, 4.9])
    x = random_gas(rng, 60, L, rmin=0.9)
    st = make_state(L, x, rng.integers(1, 3, len(x)), 2)
    pair = lj_params(2, shift=True)
    e0, v0 = peratom_by_id(make_backend("cpu"), st, pair)
    e1, v1 = peratom_by_id(CUDABackend("double", force_path=path), st, pair)
    assert np.abs(e0).max() > 0.1 and np.abs(v0).max() > 0.1
    np.testing.assert_allclose(e1, e0, rtol=0, atol=1e-12 * np.abs(e0).max())
    np.testing.assert_allclose(v1, v0, rtol=0, atol=1e-12 * np.abs(v0).max())


SCRIPT = """
units lj
lattice fcc 0.8442
region box block 0 2 0 2 0 3
create_box 2 box
create_atoms 1 box
set type 1 type/fraction 2 0.4 4321
mass * 1.0
velocity all create 1.3 87287 loop geom
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0
pair_coeff 2 2 0.8 1.1
neigh_modify every 1 delay 0 check yes
fix 1 all nve
thermo_style custom step temp
thermo 10
"""


def test_dump_of_peratom_computes_equals_cpu(tmp_path):
    """48 atoms, 10 steps: a dump of pe/atom and stress/atom every 5 steps on cuda equals
    the cpu backend's (the tallies come back only on those steps)."""
    import mdgpu
    from mdgpu.styles import load
    frames = {}
    for backend in ("cpu", "cuda"):
        sim = mdgpu.Simulation.from_string(SCRIPT, backend=backend)
        styles = load("compute")
        for cid, style, args in (("pe", "pe/atom", []), ("st", "stress/atom", ["NULL"])):
            sim.computes[cid] = styles[style].from_args(cid, "all", 1, args, sim)
        path = tmp_path / f"{backend}.dump"
        sim.commands_string(f"dump d all custom 5 {path} id c_pe c_st[*]\n"
                            "dump_modify d format float %20.15g sort id\nrun 10")
        sim.close()
        # Atom rows: the 8-column lines (timestep, count and bounds lines have 1 or 2).
        frames[backend] = np.array([[float(v) for v in ln.split()] for ln in open(path)
                                    if not ln.startswith("ITEM") and len(ln.split()) == 8])
    assert frames["cpu"].shape == (3 * 48, 8)
    np.testing.assert_allclose(frames["cuda"], frames["cpu"], rtol=0, atol=1e-12 * np.abs(frames["cpu"]).max())
