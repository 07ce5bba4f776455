"""``boundary`` with p f s m per face against LAMMPS (the lammps module, same process):
shrink-wrapped boxes and their thermo rows, atoms lost through fixed faces under
``thermo_modify lost error|warn|ignore``, dump headers, data files, refusals; and the cuda
backend under the CUDA simulator against the cpu backend (cuda_sim_boundary_cases.py)."""
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import lammps_by_id, lammps_run, mdgpu_run, script_error, write
from test_lammps_agreement import _thermo_rows

import mdgpu

HERE = os.path.dirname(os.path.abspath(__file__))

SLAB = """
units lj
boundary {boundary}
lattice fcc 0.8442
region box block 0 5 0 5 0 5
create_box 1 box
region slab block INF INF 1 3 INF INF
create_atoms 1 region slab
mass 1 1.0
velocity all create 1.5 87287 loop geom
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0
thermo_style custom step temp pe etotal press pxx pyy pzz xlo xhi ylo yhi zlo zhi ly vol density
thermo 10
fix 1 all nve
run 100
"""

GAS_2D = """
units lj
dimension 2
boundary {boundary}
region box block 0 12 0 12 -0.5 0.5 units box
create_box 1 box
create_atoms 1 random 60 4321 NULL overlap 1.0 maxtry 100 units box
mass 1 1.0
velocity all create 2.0 87287 loop all
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0
thermo_style custom step temp pe etotal press pxx pyy xlo xhi ylo yhi vol density
thermo 10
fix 1 all nve
run 100
"""


def _rows_both(tmp_path, text, backend="cpu"):
    lmp_log = str(tmp_path / "log.lammps")
    lammps_run(text, log=lmp_log).close()
    ours = tmp_path / "log.mdgpu"
    mdgpu_run(tmp_path, text, backend=backend, log=str(ours)).close()
    return _thermo_rows(open(lmp_log).read()), _thermo_rows(ours.read_text())


@pytest.mark.parametrize("boundary", ["p s p", "s s p", "p m p", "p sm p"])
def test_slab_3d_shrink_wrapped_rows_equal_lammps(tmp_path, boundary):
    ref, ours = _rows_both(tmp_path, SLAB.format(boundary=boundary))
    assert len(ref) == 12
    assert ours == ref
    ly = [float(r.split()[14]) for r in ref[1:]]
    if "s" in boundary:
        assert len(set(ly)) > 5  # the box really followed the atoms
    else:
        assert min(ly) == ly[0] == pytest.approx(5 * 1.6795962, rel=1e-6)  # never inside the initial box


@pytest.mark.parametrize("boundary", ["s s p", "s m p", "p fs p"])
def test_gas_2d_shrink_wrapped_rows_equal_lammps(tmp_path, boundary):
    text = GAS_2D.format(boundary=boundary)
    if "f" in boundary:
        text = text.replace("fix 1 all nve", "thermo_modify lost ignore\nfix 1 all nve")
    ref, ours = _rows_both(tmp_path, text)
    assert len(ref) == 12
    assert ours == ref


def test_box_after_set_up_matches_lammps_for_every_face_style(tmp_path):
    text = SLAB.format(boundary="fm sf ms").replace("run 100", "run 0")
    lmp = lammps_run(text)
    lo, hi = lmp.extract_box()[:2]
    sim = mdgpu_run(tmp_path, text)
    assert sim.state.box.lo.tolist() == lo
    assert sim.state.box.hi.tolist() == hi
    assert sim.state.box.boundary == (("f", "m"), ("s", "f"), ("m", "s"))


LOST = """
boundary f p fm
region b block 0 10 0 10 0 10 units box
create_box 1 b
create_atoms 1 single 5 5 5 units box
create_atoms 1 single 9.5 2 2 units box
create_atoms 1 single 1 2 2 units box
create_atoms 1 single 8.0 7 7 units box
create_atoms 1 single 6.0 7 0.3 units box
mass 1 1.0
velocity all set 3.0 0 0 units box
velocity all set NULL NULL -1.0 sum yes units box
pair_style lj/cut 2.5
pair_coeff 1 1 1 1
thermo_style custom step atoms temp ke pe press xlo xhi zlo zhi vol
thermo_modify lost {mode}
thermo 10
fix 1 all nve
run 50
run 50
"""


@pytest.mark.parametrize("mode", ["warn", "ignore"])
def test_lost_atoms_warn_and_ignore_like_lammps(tmp_path, mode):
    text = LOST.format(mode=mode)
    lmp_log = str(tmp_path / "log.lammps")
    lammps_run(text, log=lmp_log).close()
    ours = tmp_path / "log.mdgpu"
    sim = mdgpu_run(tmp_path, text, log=str(ours))
    sim.close()
    ref_text, our_text = open(lmp_log).read(), ours.read_text()
    strip = [r for r in _thermo_rows(ref_text) if not r.startswith("For more information")]
    assert _thermo_rows(our_text) == strip
    assert sim.state.natoms == 3 and sorted(a for _, a, _ in sim.lost_atoms) == [2, 5]
    warnings = [ln for ln in ref_text.splitlines() if ln.startswith("WARNING: Lost atoms")]
    assert [ln for ln in our_text.splitlines() if ln.startswith("WARNING: Lost atoms")] == warnings
    assert len(warnings) == (1 if mode == "warn" else 0)


def test_lost_atoms_error_like_lammps(tmp_path):
    text = LOST.format(mode="error")
    with pytest.raises(Exception) as err:
        lammps_run(text)
    assert "ERROR: Lost atoms: original 5 current 4" in str(err.value)
    msg = script_error(write(tmp_path, text))
    assert msg.endswith(": Lost atoms: original 5 current 4")
    assert ": run: step 40: atom 2 left the fixed box at step 40 (x = 10.1 2 1.8)" in msg


def test_dump_header_writes_lammps_boundary_strings(tmp_cwd):
    text = SLAB.format(boundary="p fs m").replace("run 100", "dump d all atom 10 dump.{e}\nrun 10")
    lammps_run(text.format(e="lmp")).close()
    mdgpu_run(tmp_cwd, text.format(e="ours")).close()
    ref = [ln for ln in open("dump.lmp").read().splitlines() if ln.startswith("ITEM: BOX BOUNDS")]
    ours = [ln for ln in open("dump.ours").read().splitlines() if ln.startswith("ITEM: BOX BOUNDS")]
    assert ref == ["ITEM: BOX BOUNDS pp fs mm"] * 2
    assert ours == ref


def test_read_data_shrink_wraps_and_write_data_keeps_the_box(tmp_cwd):
    text = SLAB.format(boundary="p s m").replace("run 100", "run 20\nwrite_data data.slab")
    mdgpu_run(tmp_cwd, text).close()
    back = "units lj\nboundary p s m\npair_style lj/cut 2.5\nread_data data.slab\n"
    lmp = lammps_run(back)
    sim = mdgpu_run(tmp_cwd, back)
    lo, hi = lmp.extract_box()[:2]
    assert sim.state.box.lo.tolist() == lo and sim.state.box.hi.tolist() == hi
    np.testing.assert_array_equal(sim.positions, lammps_by_id(lmp, "x"))


def _lammps_error(text):
    with pytest.raises(Exception) as err:
        lammps_run(text)
    return str(err.value)


@pytest.mark.parametrize("text,message", [
    ("boundary p ps p\n", "Both sides of boundary must be periodic"),
    ("boundary p x p\n", "Unknown boundary keyword: x"),
    ("boundary p pp\n", "Illegal boundary command: expected 3 arguments but found 2"),
    ("region b block 0 4 0 4 0 4 units box\ncreate_box 1 b\nboundary p p s\n",
     "Boundary command after simulation box is defined"),
])
def test_boundary_refusals_like_lammps(tmp_path, text, message):
    assert message in _lammps_error(text)
    assert script_error(write(tmp_path, text)).endswith(message)


def test_reference_backend_follows_the_shrink_wrapped_box_like_lammps(tmp_path):
    text = GAS_2D.format(boundary="s m p").replace("run 100", "run 40")
    ref, ours = _rows_both(tmp_path, text, backend="reference")
    assert ours == ref


def test_storage_order_after_losses_matches_lammps(tmp_path):
    """LAMMPS fills a lost atom's slot with its last atom: loop local then walks that order."""
    text = LOST.format(mode="ignore").replace("create_atoms 1 single 1 2 2 units box\n", "").replace(
        "create_box 1 b\n", "create_box 1 b\ncreate_atoms 1 random 40 991 NULL overlap 1.2 maxtry 50 units box\n") + \
        "velocity all create 1.3 5511 loop local\n"
    lmp = lammps_run(text)
    sim = mdgpu_run(tmp_path, text)
    assert sim.state.natoms == lmp.get_natoms() < 44
    np.testing.assert_allclose(sim.velocities, lammps_by_id(lmp, "v"), rtol=0, atol=1e-13)
