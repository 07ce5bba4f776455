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
