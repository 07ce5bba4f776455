"""Precision that does not depend on where the box sits: the same 256-atom LJ liquid (108 atoms
and 25 steps on the reference backend, whose forces are O(N^2)) at box offsets 0, 1e3, 1e6 and 1e7 in every
precision, and the refusals where a precision cannot resolve the skin. The cuda backend's
cases run under the simulator from tests/cuda_sim_precision.py (test_cuda_simulator.py).

The bound on |TotEng(offset) - TotEng(0)| / |TotEng(0)| after ``nsteps`` steps. Every step
rounds each stored coordinate by up to half its spacing delta, which changes an atom's
potential energy by about |F| delta with a random sign: over nsteps steps and N atoms the
per-atom total energy (thermo's normalised TotEng) moves by about
    F_rms * delta * sqrt(nsteps) / sqrt(N),
and the bound is BOUND_FACTOR times that over |TotEng|. delta per precision:
- double: float64 absolute positions: eps64 (|offset| + L) / 2.
- mixed: the same, plus the float32 rounding of a separation in the pair math (eps32 rc / 2),
  which a position perturbation of any size can flip, so two mixed runs decorrelate to it.
- single: float32 positions relative to the box's lower corner: eps32 L / 2, plus the
  separation rounding and the float64 master positions as in mixed. No term grows with the
  offset: before this design the offset entered as eps32 |offset| (0.06 at 1e6, TotEng -0.8
  instead of -4.6 after 100 steps).
"""
import math
import os
import sys

import numpy as np
import pytest

import mdgpu

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from precision_offset_system import data_text, script  # noqa: E402

OFFSETS = (0.0, 1.0e3, 1.0e6, 1.0e7)
NSTEPS = 100
CUT = 2.5
BOUND_FACTOR = 10.0
EPS32 = float(np.finfo(np.float32).eps)
EPS64 = float(np.finfo(np.float64).eps)


def run_offset(tmp_path, cells, offset, backend, precision, nsteps=NSTEPS, extra=""):
    data = tmp_path / f"data.{cells}.{offset:g}"
    data.write_text(data_text(cells, offset))
    path = tmp_path / "in.offset"
    path.write_text(script(str(data), nsteps, nsteps, extra))
    return mdgpu.Simulation.from_lammps(str(path), backend=backend, precision=precision)


def spacing_delta(precision, offset, L, cut=CUT):
    """Half the spacing of the numbers a step rounds a coordinate (or separation) to."""
    d64 = 0.5 * EPS64 * (abs(offset) + L)
    if precision == "double":
        return d64
    if precision == "mixed":
        return d64 + 0.5 * EPS32 * cut
    return 0.5 * EPS32 * L + 0.5 * EPS32 * cut + d64


def relative_bound(precision, offset, L, f_rms, energy, natoms, nsteps=NSTEPS):
    delta = spacing_delta(precision, offset, L)
    return BOUND_FACTOR * f_rms * delta * math.sqrt(nsteps) / math.sqrt(natoms) / abs(energy)


def check_offsets(tmp_path, cells, backend, precision, offsets=OFFSETS, nsteps=NSTEPS, extra=""):
    """Runs at every offset; returns [(offset, relative difference, bound)] and asserts."""
    base = run_offset(tmp_path, cells, 0.0, backend, precision, nsteps, extra)
    e0 = base.thermo["TotEng"][-1]
    f_rms = float(np.sqrt((base.forces ** 2).sum(axis=1).mean()))
    L = float(base.state.box.lengths.max())
    n = base.natoms
    rows = []
    for off in offsets[1:]:
        sim = run_offset(tmp_path, cells, off, backend, precision, nsteps, extra)
        e = sim.thermo["TotEng"][-1]
        rel = abs(e - e0) / abs(e0)
        bound = relative_bound(precision, off, L, f_rms, e0, n, nsteps)
        rows.append((off, rel, bound))
        # the box is where the data file put it, and the atoms with it
        assert sim.state.box.lo[0] == pytest.approx(off, abs=0)
        np.testing.assert_allclose(sim.positions - off, base.positions, atol=1e-3 * 0.3 + 1e-9 * off)
    for off, rel, bound in rows:
        assert rel < bound, (backend, precision, rows)
    if precision == "single":
        assert max(b for _, _, b in rows) < 1e-4  # the issue's ~1e-4 relative
    return rows


@pytest.mark.parametrize("precision", ["double", "mixed", "single"])
def test_offset_cpu(tmp_path, precision):
    check_offsets(tmp_path, 4, "cpu", precision)


def test_offset_reference(tmp_path):
    # 108 atoms and 25 steps: the reference backend's forces are O(N^2) Python loops
    check_offsets(tmp_path, 3, "reference", "double", nsteps=25)


def test_single_at_an_offset_tracks_double(tmp_path):
    """Not only the same at every offset, but right: single at 1e6 follows double at 0 to
    single's own accuracy (TotEng -0.80 instead of -4.60 before)."""
    d = run_offset(tmp_path, 4, 0.0, "cpu", "double")
    s = run_offset(tmp_path, 4, 1.0e6, "cpu", "single")
    assert s.thermo["TotEng"][-1] == pytest.approx(d.thermo["TotEng"][-1], rel=1e-5)
    assert s.thermo["PotEng"][-1] == pytest.approx(d.thermo["PotEng"][-1], rel=1e-5)


REFUSE = """
units lj
region box block {lo} {hi} 0 10 0 10 units box
create_box 1 box
create_atoms 1 single {x} 5 5 units box
create_atoms 1 single {x2} 5 5 units box
mass 1 1.0
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0
run 0
"""


@pytest.mark.parametrize("backend", ["cpu", "reference"])
def test_refuse_a_box_float64_cannot_resolve(tmp_path, backend):
    p = tmp_path / "in.big"
    p.write_text(REFUSE.format(lo=1e13, hi=1e13 + 10, x=1e13 + 2, x2=1e13 + 4))
    with pytest.raises(mdgpu.MdgpuError) as err:
        mdgpu.Simulation.from_lammps(str(p), backend=backend)
    msg = str(err.value)
    assert msg.endswith("run: precision double cannot hold this box: float64 positions are 0.00222 apart at "
                        "1e+13, more than 0.001 of the neighbour skin 0.3"), msg
    assert "\n" not in msg


def test_refuse_a_box_too_long_for_single(tmp_path):
    """Relative float32 positions in a 4000-long box are 4.9e-4 apart: more than 1/1000 of
    the skin. Mixed (float64 positions) runs the same box."""
    p = tmp_path / "in.long"
    p.write_text(REFUSE.format(lo=0, hi=4000, x=2, x2=4))
    with pytest.raises(mdgpu.MdgpuError) as err:
        mdgpu.Simulation.from_lammps(str(p), backend="cpu", precision="single")
    assert str(err.value).endswith(
        "run: precision single cannot hold this box: float32 positions relative to the box are 0.000477 apart "
        "at 4000, more than 0.001 of the neighbour skin 0.3; use --precision mixed or double"), str(err.value)
    sim = mdgpu.Simulation.from_lammps(str(p), backend="cpu", precision="mixed")
    assert sim.natoms == 2
    # the spacing follows the box's length, not its offset: the same box at 1e6 is refused
    # for the same reason, and a 100-long box at 1e6 is not
    p.write_text(REFUSE.format(lo=1e6, hi=1e6 + 100, x=1e6 + 2, x2=1e6 + 4))
    sim = mdgpu.Simulation.from_lammps(str(p), backend="cpu", precision="single")
    assert sim.natoms == 2
