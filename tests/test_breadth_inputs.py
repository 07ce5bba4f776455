"""The breadth acceptance inputs of the engine-core issue against LAMMPS (the lammps module in
the same test): a 2-D slab on a hex lattice (boundary s s p, set type on a region, fix
enforce2d) and a 2-D NVE liquid from an sq2 lattice. Step 0 to 1e-10 relative; the first 100
steps' printed rows equal LAMMPS's character for character. (The argon fluid in lj, real and
metal units is tests/test_units.py's.)"""
import os

import numpy as np
import pytest

from conftest import INPUTS, lammps_by_id, lammps_run, mdgpu_run
from test_lammps_agreement import _thermo_rows

INPUTS_2D = ["in.slab_2d", "in.liquid_2d"]


def _text(name):
    return open(os.path.join(INPUTS, name)).read()


@pytest.mark.parametrize("name", INPUTS_2D)
def test_step0_matches_lammps(tmp_path, name):
    text = _text(name).replace("run             100", "run 0")
    lmp = lammps_run(text)
    ref = {k: lmp.get_thermo(k) for k in ("pe", "ke", "temp", "press", "vol", "xlo", "xhi", "ylo", "yhi")}
    x_ref = lammps_by_id(lmp, "x")
    types_ref = lammps_by_id(lmp, "type")
    lmp.close()
    sim = mdgpu_run(tmp_path, text)
    np.testing.assert_array_equal(sim.positions, x_ref)
    np.testing.assert_array_equal(sim.state.types[np.argsort(sim.state.ids)], types_ref)
    assert np.all(sim.positions[:, 2] == 0.0)
    row = {c: sim.thermo_runs[0][c][0] for c in sim.thermo_runs[0]}
    ours = {"pe": row.get("PotEng", row.get("E_pair")), "temp": row["Temp"], "press": row["Press"]}
    for key, value in ours.items():
        assert value == pytest.approx(ref[key], rel=1e-10, abs=1e-12), key
    b = sim.state.box
    for key, value in (("xlo", b.lo[0]), ("xhi", b.hi[0]), ("ylo", b.lo[1]), ("yhi", b.hi[1]),
                       ("vol", b.volume)):
        assert value == pytest.approx(ref[key], rel=1e-12), key


@pytest.mark.parametrize("name", INPUTS_2D)
def test_forces_after_10_steps_match_lammps(tmp_path, name):
    """Per-atom forces (on the perfect lattice of step 0 they are round-off: compared once the
    atoms have moved)."""
    text = _text(name).replace("run             100", "run 10")
    lmp = lammps_run(text)
    f_ref, x_ref = lammps_by_id(lmp, "f"), lammps_by_id(lmp, "x")
    lmp.close()
    sim = mdgpu_run(tmp_path, text)
    np.testing.assert_allclose(sim.positions, x_ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(sim.forces, f_ref, rtol=1e-10, atol=1e-10 * np.abs(f_ref).max())
    assert np.abs(f_ref).max() > 0.1


@pytest.mark.parametrize("name", INPUTS_2D)
def test_100_steps_print_lammps_rows(tmp_path, name):
    text = _text(name)
    lmp_log = str(tmp_path / "log.lammps")
    lammps_run(text, log=lmp_log).close()
    ours = tmp_path / "log.mdgpu"
    sim = mdgpu_run(tmp_path, text, log=str(ours))
    sim.close()
    ref_rows, our_rows = _thermo_rows(open(lmp_log).read()), _thermo_rows(ours.read_text())
    assert len(ref_rows) == 12
    assert our_rows == ref_rows
    assert np.all(sim.velocities[:, 2] == 0.0)
