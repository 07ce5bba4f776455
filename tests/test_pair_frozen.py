"""The generic pair drivers reproduce the lj/cut kernels they replaced: forces, energy and
virial frozen from the old code (tests/data/make_frozen_forces.py, commit 9ed9208), bit for bit
in double (cpu and reference), to 1e-6 relative in mixed and single.

One known exception: the energy and virial sums of the cpu one-type (vectorised) loop in
double differ from the old kernel's in the last bit (up to 4.8e-16 relative): LLVM
reassociates that loop's reductions (FASTMATH reassoc) slightly differently for the new
code. Its forces are bit for bit; its energy and virial are held to 1e-15 relative."""
import json
import os

import numpy as np
import pytest

from lj_systems import make_state

from mdgpu.backends import make_backend
from mdgpu.styles import lookup

DATA = np.load(os.path.join(os.path.dirname(__file__), "data", "frozen_forces.npz"))
META = json.loads(str(DATA["meta"]))
RUNS = [("reference", "double"), ("cpu", "double"), ("cpu", "mixed"), ("cpu", "single")]


def _run(m, backend, precision):
    name = m["name"]
    st = make_state(DATA[f"{name}/L"], DATA[f"{name}/x"], DATA[f"{name}/types"], m["ntypes"])
    pair = lookup("pair", "lj/cut")(m["ntypes"], m["rc"])
    pair.mix, pair.shift = m["mix"], m["shift"]
    for i, j, e, s, c in m["pairs"]:
        pair.set(i, j, e, s, c)
    st.f = np.zeros_like(st.x)
    be = make_backend(backend, precision)
    be.attach(st, pair.tables(), 0.3)
    be.build_neighbors(st)
    r = be.compute_forces(st, True, True)
    order = np.argsort(st.ids)
    return st.f[order], r.energy, r.virial


@pytest.mark.parametrize("backend,precision", RUNS, ids=lambda v: v)
@pytest.mark.parametrize("m", META, ids=lambda m: m["name"])
def test_frozen_forces(m, backend, precision):
    f, e, w = _run(m, backend, precision)
    key = f"{m['name']}/{backend}/{precision}"
    f0, e0, w0 = DATA[key + "/f"], float(DATA[key + "/energy"]), DATA[key + "/virial"]
    if precision == "double":
        np.testing.assert_array_equal(f, f0)
        if backend == "cpu" and m["ntypes"] == 1:
            assert abs(e - e0) <= 1e-15 * abs(e0)
            np.testing.assert_allclose(w, w0, rtol=1e-15, atol=0)
        else:
            assert e == e0
            np.testing.assert_array_equal(w, w0)
    else:
        np.testing.assert_allclose(f, f0, rtol=0, atol=1e-6 * np.abs(f0).max())
        assert abs(e - e0) <= 1e-6 * abs(e0)
        np.testing.assert_allclose(w, w0, rtol=0, atol=1e-6 * np.abs(w0).max())
