"""cuda backend under the CUDA simulator: fix ave/chunk output and compute rdf equal the cpu
backend's (run by test_chunks.py in a subprocess with NUMBA_ENABLE_CUDASIM=1). Tiny: 32 atoms,
12 steps. Chunks and rdf are made on the host copy the cuda backend hands back at sampling steps."""
import os

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

from chunk_helpers import mdgpu_with_chunks  # noqa: E402

TEXT = """units lj
atom_style atomic
lattice fcc 0.8442
region box block 0 2 0 2 0 2
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.2 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0
fix 1 all nve
compute layers all chunk/atom bin/1d z lower 0.5
compute r all rdf 20
fix a all ave/chunk 2 3 6 layers vx density/number temp file out.chunks
run 12
"""


def test_ave_chunk_and_rdf_equal_cpu(tmp_path, monkeypatch):
    out = {}
    for backend in ("cpu", "cuda"):
        d = tmp_path / backend
        d.mkdir()
        monkeypatch.chdir(d)
        sim = mdgpu_with_chunks(TEXT, d, backend=backend)
        out[backend] = ((d / "out.chunks").read_text(), sim.computes["r"].array(sim))
    assert out["cpu"][0].count("\n") > 10
    assert out["cuda"][0] == out["cpu"][0]
    np.testing.assert_allclose(out["cuda"][1], out["cpu"][1], rtol=1e-12, atol=1e-12)
