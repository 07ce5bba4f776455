"""compute chunk/atom, com/chunk and fix ave/chunk against LAMMPS (the lammps module)."""
import os
import subprocess
import sys

import numpy as np
import pytest

import mdgpu
from chunk_helpers import mdgpu_with_chunks
from conftest import INPUTS, lammps_run
from mdgpu import styles

HERE = os.path.dirname(os.path.abspath(__file__))
POISEUILLE = os.path.join(INPUTS, "in.chunks_poiseuille")


def lammps_in(tmp_path, text):
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        return lammps_run(text)
    finally:
        os.chdir(cwd)


def test_poiseuille_ave_chunk_files_equal_lammps(tmp_path):
    text = open(POISEUILLE).read()
    (tmp_path / "m").mkdir()
    (tmp_path / "l").mkdir()
    cwd = os.getcwd()
    os.chdir(tmp_path / "m")
    try:
        mdgpu_with_chunks(text, tmp_path / "m")
    finally:
        os.chdir(cwd)
    lammps_in(tmp_path / "l", text).close()
    for name in ("profile.chunks", "types.chunks"):
        ours = (tmp_path / "m" / name).read_text()
        ref = (tmp_path / "l" / name).read_text()
        assert ours.count("\n") > 10
        assert ours == ref, name


HEAD = """units lj
atom_style atomic
boundary p p f
lattice fcc 0.8442
region box block 0 4 0 4 0 5
create_box 2 box
create_atoms 1 box
set type 1 type/fraction 2 0.3 8811
mass 1 1.0
mass 2 3.0
velocity all create 1.5 4411 loop geom
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0
fix 1 all nve
fix 3 all wall/reflect zlo EDGE zhi EDGE
region lower block INF INF INF INF INF 2.5
group lower region lower
"""

VARIANTS = {
    "bin2d_box_center": "compute c all chunk/atom bin/2d x center 1.3 z 0.7 1.1 units box",
    "bin3d_reduced_compress": "compute c lower chunk/atom bin/3d x lower 0.3 y lower 0.5 z upper 0.2 units reduced compress yes",
    "bin1d_bound_discard_yes": "compute c all chunk/atom bin/1d z 0.25 0.5 bound z 1.0 6.0 discard yes",
    "bin1d_bound_mixed": "compute c all chunk/atom bin/1d z lower 0.5 bound z 1.5 INF units box".replace("INF", "upper"),
    "bin1d_bound_discard_no": "compute c all chunk/atom bin/1d y 0.1 0.7 bound y 0.5 3.0 discard no",
    "type_group": "compute c lower chunk/atom type",
    "type_compress": "compute c lower chunk/atom type compress yes",
}


@pytest.mark.parametrize("case", sorted(VARIANTS))
def test_chunk_ids_per_atom_and_com_equal_lammps(tmp_path, case):
    text = HEAD + VARIANTS[case] + "\ncompute m all com/chunk c\nrun 40\n"
    sim = mdgpu_with_chunks(text, tmp_path)
    chunk, com = sim.computes["c"], sim.computes["m"]
    ours = chunk.peratom(sim)[np.argsort(sim.state.ids)]
    lmp = lammps_in(tmp_path, text + "thermo_style custom step c_c c_m[1][1]\nrun 0\n")
    from lammps import LMP_STYLE_ATOM, LMP_STYLE_GLOBAL, LMP_TYPE_ARRAY, LMP_TYPE_VECTOR
    n = lmp.extract_setting("nlocal")
    ids = lmp.numpy.extract_atom("id")[:n]
    ref = lmp.numpy.extract_compute("c", LMP_STYLE_ATOM, LMP_TYPE_VECTOR)[:n][np.argsort(ids)]
    assert ref.max() > 1 and (ours > 0).sum() > 10
    np.testing.assert_array_equal(ours, ref)
    assert chunk.scalar(sim) == lmp.extract_compute("c", LMP_STYLE_GLOBAL, 0)
    ref_com = lmp.numpy.extract_compute("m", LMP_STYLE_GLOBAL, LMP_TYPE_ARRAY)
    np.testing.assert_allclose(com.array(sim), ref_com, rtol=1e-10, atol=1e-10)


FILES = {
    "bin2d_window_none": ("compute c all chunk/atom bin/2d x lower 1.0 z lower 1.0",
                          "fix a all ave/chunk 2 3 10 c vx vz fy density/mass temp norm none ave window 2 file out.chunks"),
    "compress_running_format": ("compute c lower chunk/atom bin/1d z lower 0.3 compress yes",
                                "fix a all ave/chunk 4 2 20 c mass vy temp norm sample ave running format %.8g title1 '#' file out.chunks"),
    "type_adof_cdof": ("compute c all chunk/atom type",
                       "fix a lower ave/chunk 1 10 10 c temp vx density/number adof 2 cdof 1.5 file out.chunks"),
    "peratom_compute": ("compute c all chunk/atom bin/1d x lower 1.0\ncompute k all chunk/atom bin/1d z lower 0.5",
                        "fix a all ave/chunk 5 2 10 c c_k density/number file out.chunks"),
}


@pytest.mark.parametrize("case", sorted(FILES))
def test_ave_chunk_file_variants_equal_lammps(tmp_path, case):
    comp, fix = FILES[case]
    text = HEAD + comp + "\n" + fix + "\nrun 60\n"
    (tmp_path / "m").mkdir()
    (tmp_path / "l").mkdir()
    cwd = os.getcwd()
    os.chdir(tmp_path / "m")
    try:
        mdgpu_with_chunks(text, tmp_path / "m")
    finally:
        os.chdir(cwd)
    lammps_in(tmp_path / "l", text).close()
    ours = (tmp_path / "m" / "out.chunks").read_text()
    ref = (tmp_path / "l" / "out.chunks").read_text()
    assert ours.count("\n") > 6
    assert ours == ref


def _sim(tmp_path):
    return mdgpu_with_chunks(HEAD + "run 0\n", tmp_path)


@pytest.mark.parametrize("args, message", [
    ("bin/1d w lower 0.5", "Illegal compute chunk/atom dimension w"),
    ("bin/1d x lower -0.5", "Illegal compute chunk/atom bin/1d command"),
    ("bin/2d x lower 0.5 x lower 0.5", "Illegal compute chunk/atom bin/2d command"),
    ("bin/1d x", "Illegal compute chunk/atom command: missing argument(s)"),
    ("bin/1d x lower 0.5 bogus 1", "Unknown compute chunk/atom keyword bogus"),
    ("type discard mixed", "Compute chunk/atom without bins cannot use discard mixed"),
    ("molecule", "Compute chunk/atom molecule for non-molecular system"),
    ("bin/1d x lower 0.5 compress maybe",
     "Expected boolean parameter instead of 'maybe' in input script or data file"),
])
def test_chunk_atom_refusals_are_lammps_one_liners(tmp_path, args, message):
    sim = _sim(tmp_path)
    with pytest.raises(mdgpu.MdgpuError) as err:
        styles.lookup("compute", "chunk/atom").from_args("c", "all", 1, args.split(), sim)
    assert str(err.value) == message
    with pytest.raises(Exception) as lerr:
        lammps_in(tmp_path, HEAD + f"compute c all chunk/atom {args}\nrun 0\n")
    assert str(lerr.value).startswith(f"ERROR: {message} (")


def test_ids_once_with_nchunk_every_refused_at_init(tmp_path):
    sim = _sim(tmp_path)
    comp = styles.lookup("compute", "chunk/atom").from_args(
        "c", "all", 1, "bin/1d x lower 0.5 ids once nchunk every".split(), sim)
    comp.at_definition(sim, np.ones(3))
    with pytest.raises(mdgpu.MdgpuError) as err:
        comp.init(sim)
    msg = "Compute chunk/atom ids once but nchunk is not once"
    assert str(err.value) == msg
    with pytest.raises(Exception) as lerr:
        lammps_in(tmp_path, HEAD + "compute c all chunk/atom bin/1d x lower 0.5 ids once nchunk every\nrun 0\n")
    assert str(lerr.value).startswith(f"ERROR: {msg} (")


@pytest.mark.parametrize("args, message", [
    ("5 4 22 c vx", "Inconsistent fix ave/chunk nevery/nrepeat/nfreq values"),
    ("5 5 20 c vx", "Inconsistent fix ave/chunk nevery/nrepeat/nfreq values"),
    ("0 4 20 c vx", "Illegal fix ave/chunk nevery value: 0"),
    ("5 4 20 nope vx", "Chunk/atom compute nope does not exist or is incorrect style for fix ave/chunk"),
    ("5 4 20 t vx", "Chunk/atom compute t does not exist or is incorrect style for fix ave/chunk"),
    ("5 4 20 c vx norm bogus", "Unknown fix ave/chunk norm mode: bogus"),
    ("5 4 20 c c_nope", "Compute ID nope for fix ave/chunk does not exist"),
    ("5 4 20 c vx ave window 0", "Illegal fix ave/chunk number of windows: 0"),
])
def test_ave_chunk_refusals_are_lammps_one_liners(tmp_path, args, message):
    text = HEAD + "compute c all chunk/atom bin/1d x lower 0.5\n"
    sim = _sim(tmp_path)
    sim.computes["c"] = styles.lookup("compute", "chunk/atom").from_args("c", "all", 1, "bin/1d x lower 0.5".split(), sim)
    sim.computes["t"] = styles.lookup("compute", "rdf").from_args("t", "all", 1, ["10"], sim)
    with pytest.raises(mdgpu.MdgpuError) as err:
        fix = styles.lookup("fix", "ave/chunk").from_args("a", "all", 1, args.split())
        fix.at_definition(sim, np.ones(3))
    assert str(err.value) == message
    with pytest.raises(Exception) as lerr:
        lammps_in(tmp_path, text + "compute t all temp\n" + f"fix a all ave/chunk {args}\nrun 0\n")
    assert str(lerr.value).startswith(f"ERROR: {message} (")


