"""The generic pair drivers reproduce the lj/cut kernels they replaced: forces, energy and
virial frozen from the old code (tests/data/make_frozen_forces.py, commit 9ed9208), bit for bit
in double (cpu and reference), to 1e-6 relative in mixed and single.

The numbers are those of the drivers as loaded from numba's on-disk cache, which is what the
old kernels gave when they were frozen and what every run after the first uses. A process that
compiles a parallel driver itself runs the prange body as compiled in its own module; the cache
holds that body after LLVM re-optimised it with its caller, and in the one-type (vectorised)
loop the two group the off-diagonal virial products differently (last bit, the old kernels
did the same). So when this process compiled a driver, the cases are recomputed in a fresh
process, which must find every driver in the cache."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
if HERE not in sys.path:  # run as a script (the fresh process below)
    sys.path.insert(0, HERE)

from lj_systems import make_state  # noqa: E402

from mdgpu.backends import make_backend  # noqa: E402
from mdgpu.backends.cpu import pair_kernels  # noqa: E402
from mdgpu.pair import lj_cut  # noqa: E402
from mdgpu.styles import lookup  # noqa: E402

DATA = np.load(os.path.join(HERE, "data", "frozen_forces.npz"))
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
    return st.f[order], np.float64(r.energy), np.asarray(r.virial, float)


def _compiled_here():
    """Names of the lj/cut drivers this process compiled rather than loaded from the cache."""
    out = []
    for precision in ("double", "mixed", "single"):
        for d in pair_kernels.kernels(lj_cut.evaluate, lj_cut.params, precision, True):
            if d.stats.cache_misses:
                out.append(f"{d.__name__}/{precision}")
    return out


def compute_all():
    """{key: array} of every case and run, keys as in the frozen file."""
    out = {}
    for m in META:
        for backend, precision in RUNS:
            key = f"{m['name']}/{backend}/{precision}"
            out[key + "/f"], out[key + "/energy"], out[key + "/virial"] = _run(m, backend, precision)
    return out


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    res = compute_all()
    if not _compiled_here():
        return res
    # This process compiled (and cached) drivers: recompute where they load from the cache.
    path = str(tmp_path_factory.mktemp("frozen") / "now.npz")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([os.path.dirname(HERE), os.environ.get("PYTHONPATH", "")]))
    proc = subprocess.run([sys.executable, os.path.abspath(__file__), path], env=env, capture_output=True,
                          text=True, timeout=900)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    with np.load(path) as z:
        return {k: z[k] for k in z.files}


@pytest.mark.parametrize("backend,precision", RUNS, ids=lambda v: v)
@pytest.mark.parametrize("m", META, ids=lambda m: m["name"])
def test_frozen_forces(results, m, backend, precision):
    key = f"{m['name']}/{backend}/{precision}"
    f, e, w = results[key + "/f"], float(results[key + "/energy"]), results[key + "/virial"]
    f0, e0, w0 = DATA[key + "/f"], float(DATA[key + "/energy"]), DATA[key + "/virial"]
    if precision == "double":
        np.testing.assert_array_equal(f, f0)
        assert e == e0
        np.testing.assert_array_equal(w, w0)
    else:
        np.testing.assert_allclose(f, f0, rtol=0, atol=1e-6 * np.abs(f0).max())
        assert abs(e - e0) <= 1e-6 * abs(e0)
        np.testing.assert_allclose(w, w0, rtol=0, atol=1e-6 * np.abs(w0).max())


if __name__ == "__main__":
    # The fresh process of the fixture: every driver must come from the cache.
    res = compute_all()
    missed = _compiled_here()
    if missed:
        sys.exit(f"numba's cache did not provide the drivers {missed}")
    np.savez(sys.argv[1], **res)
