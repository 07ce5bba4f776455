"""dump xtc against LAMMPS's own dump xtc: the same input in both engines, both files decoded
by MDAnalysis's XTC reader: steps, times, boxes and coordinates equal (the coordinates are
stored as integers of 1/precision, so equal positions give equal numbers)."""
import os
import subprocess
import sys

import numpy as np
import pytest

import mdgpu
from conftest import mdgpu_run

from MDAnalysis.lib.formats.libmdaxdr import XTCFile

BASE = """
units           {units}
atom_style      atomic
lattice         fcc {lat}
region          box {region}
create_box      1 box
create_atoms    1 box
mass            1 {mass}
velocity        all create {temp} 87287 loop geom
pair_style      lj/cut {cut}
pair_coeff      1 1 {eps} {sig} {cut}
neighbor        {skin} bin
fix             1 all nve
dump            d all xtc 10 {path}
{modify}
thermo          10
run             30
"""

LJ = dict(units="lj", lat=0.8442, region="block 0 4 0 4 0 4", mass=1.0, temp=3.0, cut=2.5, eps=1.0, sig=1.0,
          skin=0.3)
REAL = dict(units="real", lat=5.26, region="block 0 3 0 3 0 3", mass=39.948, temp=120.0, cut=8.5, eps=0.2381,
            sig=3.405, skin=2.0)
TRI = dict(LJ, region="prism 0 4 0 4 0 4 0.6 -0.4 0.3")


def lammps_binary(tmp_path, text):
    """LAMMPS's own ``lmp`` on ``text``: through the Python module the XTC stream of a dump
    is not flushed when the instance closes (the file stops at 4096 bytes)."""
    path = tmp_path / "in.lammps"
    path.write_text(text)
    lmp = os.path.join(os.path.dirname(sys.executable), "lmp")
    subprocess.run([lmp, "-in", str(path), "-log", "none", "-screen", "none", "-nocite"], check=True,
                   cwd=tmp_path, timeout=300)


def frames(path):
    with XTCFile(path) as f:
        return [(fr.step, fr.time, np.array(fr.box), np.array(fr.x)) for fr in f]


@pytest.mark.parametrize("case,modify", [
    (LJ, ""),
    (LJ, "dump_modify d unwrap yes precision 100000"),
    (REAL, ""),
    (REAL, "dump_modify d sfactor 0.2 tfactor 2.0 unwrap yes"),
    (TRI, "dump_modify d unwrap yes"),
], ids=["lj", "lj-unwrap-precision", "real", "real-factors", "triclinic-unwrap"])
def test_dump_xtc_equals_lammps(tmp_path, case, modify):
    ours, theirs = str(tmp_path / "ours.xtc"), str(tmp_path / "lammps.xtc")
    sim = mdgpu_run(tmp_path, BASE.format(path=ours, modify=modify, **case))
    sim.close()
    lammps_binary(tmp_path, BASE.format(path=theirs, modify=modify, **case))
    a, b = frames(ours), frames(theirs)
    assert [f[0] for f in a] == [f[0] for f in b] == [0, 10, 20, 30]
    for (sa, ta, ba, xa), (sb, tb, bb, xb) in zip(a, b):
        assert ta == tb
        np.testing.assert_array_equal(ba, bb)
        assert xa.shape == xb.shape
        # same float32 inputs give the same stored integers; positions after 30 steps of two
        # engines agree to far below the 1/precision grid, so at most one grid step apart
        np.testing.assert_allclose(xa, xb, rtol=0, atol=1.01 / float(
            modify.split("precision ")[1].split()[0]) if "precision" in modify else 1.01e-3)
    # step 0 is the same configuration in both engines: identical numbers
    np.testing.assert_array_equal(a[0][3], b[0][3])


def test_dump_xtc_appends_after_close_and_reads_in_mdanalysis(tmp_path):
    path = str(tmp_path / "t.xtc")
    sim = mdgpu_run(tmp_path, BASE.format(path=path, modify="", **LJ))
    sim.close()
    sim.run(20)  # a run after close() goes on appending
    sim.close()
    steps = [f[0] for f in frames(path)]
    assert steps == [0, 10, 20, 30, 40, 50]
    import MDAnalysis as mda
    u = mda.Universe.empty(256, trajectory=False)
    u.load_new(path)
    assert len(u.trajectory) == 6


@pytest.mark.parametrize("line,message", [
    ("dump e all xtc 10 x.xtc extra", "Illegal dump xtc command"),
    ("dump_modify d precision 50", "Illegal dump_modify command"),
    ("dump_modify d sfactor 0", "Illegal dump_modify sfactor value (must be > 0.0)"),
    ("dump_modify d tfactor -1", "Illegal dump_modify tfactor value (must be > 0.0)"),
    ("dump_modify d sort off", "Dump xtc requires sorting by atom ID"),
])
def test_dump_xtc_refusals(tmp_path, line, message):
    text = BASE.format(path=str(tmp_path / "t.xtc"), modify=line, **LJ)
    with pytest.raises(mdgpu.MdgpuError) as err:
        mdgpu_run(tmp_path, text)
    assert message in str(err.value)


def test_dump_xtc_lj_warning(tmp_path):
    sim = mdgpu_run(tmp_path, BASE.format(path=str(tmp_path / "t.xtc"), modify="", **LJ), log=str(tmp_path / "log"))
    sim.close()
    assert "WARNING: No automatic unit conversion to XTC file format conventions possible for units lj" in \
        open(tmp_path / "log").read()
    assert os.path.getsize(tmp_path / "t.xtc") > 0
