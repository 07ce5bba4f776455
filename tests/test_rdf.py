"""compute rdf against LAMMPS's compute rdf (same saved configuration) and MDAnalysis's InterRDF."""
import os

import numpy as np
import pytest

import mdgpu
from conftest import INPUTS, lammps_run, write
from mdgpu import styles

DATA = os.path.join(INPUTS, "data.rdf_liquid")  # 256-atom two-type LJ liquid written by LAMMPS


def head(cut):
    return f"""units lj
atom_style atomic
read_data {DATA}
pair_style lj/cut {cut}
pair_coeff * * 1.0 1.0
"""


def mdgpu_rdf(tmp_path, cut, args, extra=""):
    sim = mdgpu.Simulation.from_lammps(write(tmp_path, head(cut) + extra + "run 0\n"), backend="cpu")
    comp = styles.lookup("compute", "rdf").from_args("r", "all", 1, args.split(), sim)
    sim.computes["r"] = comp
    comp.init(sim)
    return sim, comp


def lammps_rdf(cut, args, extra=""):
    from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_ARRAY
    lmp = lammps_run(head(cut) + extra + f"compute r all rdf {args}\n"
                     "thermo_style custom step c_r[1][2]\nrun 0\n")
    return lmp.numpy.extract_compute("r", LMP_STYLE_GLOBAL, LMP_TYPE_ARRAY).copy()


@pytest.mark.parametrize("cut, args", [
    (2.5, "50"),
    (2.5, "40 1 1 1 2 2 2 * * 2 1"),   # a type pair in two histograms, ranges with duplicates
    (2.5, "30 1* 2 1 1*2 cutoff 2.0"),
    (4.0, "80 1 2 * *"),               # Rc > L/2: atoms meet their own periodic images
    (4.0, "64 * * cutoff 3.9"),
])
def test_array_equals_lammps(tmp_path, cut, args):
    sim, comp = mdgpu_rdf(tmp_path, cut, args)
    ours = comp.array(sim)
    ref = lammps_rdf(cut, args)
    assert ours.shape == ref.shape
    np.testing.assert_allclose(ours, ref, rtol=1e-10, atol=1e-10)
    assert ref[:, 1].max() > 1.5  # a liquid's first peak: the comparison is not of zeros


def test_group_subset_equals_lammps(tmp_path):
    extra = "region half block 0 4 INF INF INF INF units box\ngroup half region half\n"
    sim = mdgpu.Simulation.from_lammps(write(tmp_path, head(2.5) + extra + "run 0\n"), backend="cpu")
    bit = sim.groups.bit("half")
    assert 0 < sim.state.in_group(bit).sum() < sim.state.natoms
    comp = styles.lookup("compute", "rdf").from_args("r", "half", bit, ["25", "1", "2"], sim)
    comp.init(sim)
    from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_ARRAY
    lmp = lammps_run(head(2.5) + extra + "compute r half rdf 25 1 2\nthermo_style custom step c_r[1][2]\nrun 0\n")
    ref = lmp.numpy.extract_compute("r", LMP_STYLE_GLOBAL, LMP_TYPE_ARRAY)
    np.testing.assert_allclose(comp.array(sim), ref, rtol=1e-10, atol=1e-10)


def test_cutoff_beyond_ghost_range_is_refused_as_lammps(tmp_path):
    sim, _ = mdgpu_rdf(tmp_path, 2.5, "10")
    comp = styles.lookup("compute", "rdf").from_args("r", "all", 1, ["10", "cutoff", "2.9"], sim)
    with pytest.raises(mdgpu.MdgpuError) as err:
        comp.init(sim)
    msg = ("Compute rdf cutoff plus skin 3.1999999999999997 exceeds ghost atom range 2.8 - "
           "use comm_modify cutoff command to increase it")
    assert str(err.value) == msg
    with pytest.raises(Exception) as lerr:
        lammps_rdf(2.5, "10 cutoff 2.9")
    assert str(lerr.value).startswith(f"ERROR: {msg} (")


@pytest.mark.parametrize("args, message", [
    ("0", "Illegal compute rdf command: Nbin must be at least 1, got 0"),
    ("10 1", "Illegal compute rdf command: type arguments come in pairs (itype jtype)"),
    ("10 1 3", "atom type 3 is out of range 1-2"),
    ("10 cutoff", "Illegal compute rdf command: missing value for keyword cutoff"),
    ("10 cutoff 2.0 extra", "Illegal compute rdf command: unknown keyword extra"),
])
def test_argument_refusals(tmp_path, args, message):
    sim, _ = mdgpu_rdf(tmp_path, 2.5, "10")
    with pytest.raises(mdgpu.MdgpuError) as err:
        styles.lookup("compute", "rdf").from_args("r", "all", 1, args.split(), sim)
    assert str(err.value) == message
    with pytest.raises(Exception):  # LAMMPS refuses the same words
        lammps_rdf(2.5, args)


def test_agrees_with_mdanalysis_interrdf_on_the_same_frames(tmp_path):
    """InterRDF (exclusion_block (1, 1) for one group, none for two) normalises like LAMMPS:
    ordered pairs over n_a n_b - duplicates, shell volume over box volume. They differ where
    definitions differ: MDAnalysis takes the minimum image only (so Rc < L/2 here) and closes
    the last bin at r = Rc; and its frames are float32. So both are evaluated on the same
    float32 frames, and agree to rounding (1e-12): bin edges are made differently
    (linspace vs m dr)."""
    from MDAnalysis.analysis.rdf import InterRDF
    sim, comp = mdgpu_rdf(tmp_path, 2.5, "50 * * 1 2", extra="fix 1 all nve\n")
    sim.keep(10)
    sim.run(40)
    u = sim.universe("wrapped")
    assert len(u.trajectory) == 5
    by_id = np.argsort(sim.state.ids)
    arrays = []
    for ts in u.trajectory:
        x = np.empty((u.atoms.n_atoms, 3))
        x[by_id] = ts.positions.astype(np.float64)
        sim.state.x = x
        sim.state.box.hi = sim.state.box.lo + ts.dimensions[:3].astype(np.float64)
        comp.clear()
        arrays.append(comp.compute_array(sim))
    ours = np.mean(arrays, axis=0)
    L = float(ts.dimensions[0])
    assert 2.5 < L / 2
    for col, (ga, gb) in ((1, (u.atoms, u.atoms)), (3, (u.select_atoms("type 1"), u.select_atoms("type 2")))):
        same = ga == gb
        res = InterRDF(ga, gb, nbins=50, range=(0.0, 2.5), exclusion_block=(1, 1) if same else None).run()
        np.testing.assert_allclose(res.results.bins, ours[:, 0], rtol=1e-12)
        np.testing.assert_allclose(res.results.rdf, ours[:, col], rtol=1e-12, atol=1e-12)
        assert res.results.rdf.max() > 1.5


def test_2d_array_equals_lammps(tmp_path):
    text = """units lj
dimension 2
atom_style atomic
lattice sq2 0.8
region box block 0 8 0 8 -0.5 0.5
create_box 2 box
create_atoms 1 box
set type 1 type/fraction 2 0.3 2917
mass * 1.0
velocity all create 1.5 4711 loop geom
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0
fix 1 all nve
fix 2 all enforce2d
run 30
"""
    sim = mdgpu.Simulation.from_lammps(write(tmp_path, text), backend="cpu")
    comp = styles.lookup("compute", "rdf").from_args("r", "all", 1, "40 1 1 * 2".split(), sim)
    comp.init(sim)
    from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_ARRAY
    lmp = lammps_run(text + "compute r all rdf 40 1 1 * 2\nthermo_style custom step c_r[1][2]\nrun 0\n")
    ref = lmp.numpy.extract_compute("r", LMP_STYLE_GLOBAL, LMP_TYPE_ARRAY)
    # 30 steps of the same dynamics: positions agree to ~1e-12, well inside a bin's width
    np.testing.assert_allclose(comp.array(sim), ref, rtol=1e-10, atol=1e-10)
