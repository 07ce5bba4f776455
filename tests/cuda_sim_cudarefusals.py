"""cuda backend under the CUDA simulator (collected by test_cuda_simulator.py with
NUMBA_ENABLE_CUDASIM=1) against the cpu backend for the primitives that used to be refused:
sums of unwrapped positions (fix addforce's fix_modify virial) and compute msd in a triclinic
box, and fix indent, fix wall/region, those sums and msd in single precision (positions on
the device relative to the box's corner, backends/cuda/origin.py). Tiny systems: 32 atoms,
10 steps a case.

Tolerances. Double: the cpu backend's rows to rtol 1e-10 (only the order of float64 sums
differs), as the other simulator cases. Single: both backends run single precision with the
box at 1e6 (the offset test's system, tests/precision_offset_system.py), compared with the
standard of cuda_sim_precision.py's single-vs-cpu test: positions to 1e-4 absolute and
thermo columns to rtol 1e-5, the float32 rounding of positions relative to the box (eps32 L / 2
~ 2e-7 here) carried through 10 steps. Columns that cross zero (pressure components, the
force on the indenter) get that 1e-5 relative to their largest magnitude in the run; msd
columns an absolute MSD_ATOL: at step 0 they are the float32 rounding of the box lengths the
device unwraps with (its own wraps' lengths) against the float64 ones of the reference table,
times the initial images (|image| <= 2), squared. A primitive left in the wrong frame is off by the offset: the indenter and the region wall
would miss every atom, m x and msd by ~1e6.
"""
import os
import sys

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1":
    pytest.skip("needs NUMBA_ENABLE_CUDASIM=1", allow_module_level=True)

import mdgpu  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from precision_offset_system import DENSITY, data_text  # noqa: E402

# 32 atoms in a 2x2x2 fcc prism, two types, images in every component (the unmap's tilt terms
# enter each sum), a short cutoff to keep the simulator's work small
PRISM = """
units lj
lattice fcc 0.8442
region box prism 0 2 0 2 0 2 0.4 -0.3 0.2
create_box 2 box
create_atoms 1 box
set type 1 type/fraction 2 0.3 8811
mass 1 1.0
mass 2 2.0
region half block INF INF INF INF INF 1
group half region half
set group half image 1 -2 1
set type 2 image -1 1 -2
velocity all create 1.5 87287 loop geom
pair_style lj/cut 1.5
pair_coeff * * 1.0 1.0 1.5
neigh_modify delay 0 every 1 check yes
{shift}
fix 1 all nve
fix a half addforce 0.1 -0.2 0.3
fix_modify a virial yes
compute m all msd com yes
compute m2 half msd
thermo_style custom step temp pe etotal press pxx pyy pzz pxy pxz pyz c_m[1] c_m[2] c_m[3] c_m[4] c_m2[4]
thermo 5
run 10
"""

OFFSET = 1.0e6
L = 2 * (4.0 / DENSITY) ** (1.0 / 3.0)  # the offset system's box length with cells = 2
C = OFFSET + 0.5 * L
# an indenter sphere at the box centre, a spherical region wall around it (every atom inside:
# the box's half diagonal is 2.91), the sums of unwrapped positions and msd
SINGLE = """
units lj
atom_style atomic
read_data {data}
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve
""" + f"""fix 2 all indent 10.0 sphere {C!r} {C!r} {C!r} 1.0 units box
region ball sphere {C!r} {C!r} {C!r} 3.2 units box side in
fix 3 all wall/region ball harmonic 2.0 1.0 1.3
fix a all addforce 0.1 -0.2 0.3
fix_modify a virial yes
compute m all msd com yes
compute m2 all msd
thermo_style custom step temp pe etotal press pxx pyy pzz pxy f_2 f_2[1] f_2[2] f_2[3] &
  f_3 f_3[1] f_3[3] c_m[1] c_m[4] c_m2[4]
thermo 5
run 10
"""
MSD_ATOL = (float(np.finfo(np.float32).eps) * L * 2) ** 2
# columns that cross zero: compared against their largest magnitude
SIGNED = ("Press", "Pxx", "Pyy", "Pzz", "Pxy", "Pxz", "Pyz", "f_2[1]", "f_2[2]", "f_2[3]", "f_3[1]", "f_3[3]")


def _run_text(tmp_path, text, backend, precision):
    path = tmp_path / f"in.{backend}.{precision}"
    path.write_text(text)
    sim = mdgpu.Simulation.from_lammps(str(path), backend=backend, precision=precision)
    sim.close()
    return sim


def _compare(gpu, cpu, rtol, signed=(), msd_atol=1e-12):
    assert set(gpu.thermo) == set(cpu.thermo)
    for key in cpu.thermo:
        ref = np.asarray(cpu.thermo[key], dtype=np.float64)
        atol = rtol * np.abs(ref).max() if key in signed else (msd_atol if key.startswith("c_m") else 1e-12)
        np.testing.assert_allclose(gpu.thermo[key], ref, rtol=rtol, atol=atol, err_msg=key)


def test_triclinic_unwrapped_sums_and_msd_double(tmp_path):
    text = PRISM.format(shift="")
    cpu, gpu = _run_text(tmp_path, text, "cpu", "double"), _run_text(tmp_path, text, "cuda", "double")
    assert np.abs(gpu.state.image).max() >= 1  # the images the unmap has to carry
    assert max(gpu.thermo["c_m[4]"]) > 0.0
    _compare(gpu, cpu, 1e-10)


def test_triclinic_unwrapped_sums_and_msd_single_at_offset(tmp_path):
    shift = "change_box all " + " ".join(f"{d} delta {OFFSET!r} {OFFSET!r}" for d in "xyz") + " remap units box"
    text = PRISM.format(shift=shift)
    cpu, gpu = _run_text(tmp_path, text, "cpu", "single"), _run_text(tmp_path, text, "cuda", "single")
    assert gpu.state.box.lo[0] == pytest.approx(OFFSET, abs=0)
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-4)
    _compare(gpu, cpu, 1e-5, SIGNED, MSD_ATOL)


def test_indent_region_wall_unwrapped_single_at_offset(tmp_path):
    data = tmp_path / "data.offset"
    data.write_text(data_text(2, OFFSET))
    text = SINGLE.replace("{data}", str(data))
    cpu, gpu = _run_text(tmp_path, text, "cpu", "single"), _run_text(tmp_path, text, "cuda", "single")
    assert min(abs(e) for e in cpu.thermo["f_2"]) > 0.0 and min(abs(e) for e in cpu.thermo["f_3"]) > 0.0
    np.testing.assert_allclose(gpu.positions, cpu.positions, rtol=0, atol=1e-4)
    _compare(gpu, cpu, 1e-5, SIGNED, MSD_ATOL)
