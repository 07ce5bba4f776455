"""The box flip of fix deform and fix npt/nph (``flip yes``, LAMMPS's default) against LAMMPS in
the same process: an xy shear that flips three times (nvt/sllod, remap v), xz and yz shear that
flip (yz's flip moves xz by xy), npt runs whose shear stress flips xy, and yz (moving xz by
xy); each compared row for row, with the dumped box bounds and tilts, LAMMPS's neighbour-build
count (deform: the flip forces a build), the final tilts, positions and image flags by id. A
non-periodic x never flips, the reference backend flips as cpu, a backend without
Backend.box_flip refuses, and LAMMPS's refusals come as one-line errors. The cuda backend's
flips are checked against the cpu backend under the simulator (cuda_sim_cudaflip.py).

Agreement: every printed row character for character; box bounds and tilts within 1e-12;
positions by id within 1e-8; image flags equal."""
import numpy as np
import pytest

import mdgpu
from mdgpu.backends.base import Backend
from mdgpu.backends.cpu.backend import CPUBackend
from mdgpu.errors import NotSupportedError
from conftest import lammps_by_id, lammps_run, script_error, write
from test_triclinic import thermo_rows

HEAD = """
units           lj
lattice         fcc 0.8442
region          box prism 0 4 0 4 0 4 {tilt}
boundary        {bnd}
create_box      1 box
create_atoms    1 {where}
mass            1 1.0
velocity        all create {t} 87287 loop geom
pair_style      lj/cut 2.5
pair_coeff      1 1 1.0 1.0 2.5
"""

SLLOD = HEAD.format(tilt="0 0 0", bnd="p p p", where="box", t=1.0) + """
fix             1 all nvt/sllod temp 1.0 1.0 0.5
fix             2 all deform 1 xy erate 2.0 remap v
compute         td all temp/deform
thermo_style    custom step temp c_td pe etotal press pxy lx xy
thermo          10
dump            1 all atom 25 {dump}
run             51
run             249 start 0
"""

XZYZ = HEAD.format(tilt="0.6 0 0", bnd="p p p", where="box", t=1.0) + """
fix             1 all nve
fix             2 all deform 1 xz erate 1.0 yz erate -1.5 remap x
thermo_style    custom step temp pe etotal press pxz pyz xy xz yz
thermo          10
dump            1 all atom 25 {dump}
run             300
"""

NPT = HEAD.format(tilt="1.9 0 0", bnd="p p p", where="box", t=1.2) + """
fix             1 all npt temp 1.2 1.2 0.5 x 1.0 1.0 1.0 y 1.0 1.0 1.0 z 1.0 1.0 1.0 xy -3.0 -3.0 0.5
thermo_style    custom step temp pe press vol xy pxy econserve
thermo          10
dump            1 all atom 25 {dump}
run             150
"""

# yz driven past 0.6 ly with xy tilted: the yz flip moves xz by xy (the barostat's xz follows)
NPT_YZ = HEAD.format(tilt="0.5 0 1.9", bnd="p p p", where="box", t=1.2) + """
fix             1 all npt temp 1.2 1.2 0.5 x 1.0 1.0 1.0 y 1.0 1.0 1.0 z 1.0 1.0 1.0 yz -3.0 -3.0 0.5 &
                xz 0 0 0.5 xy 0 0 0.5
thermo_style    custom step temp pe press vol xy xz yz econserve
thermo          10
dump            1 all atom 25 {dump}
run             150
"""


def builds(text):
    return [line for line in text.splitlines() if line.startswith(("Neighbor list builds", "Dangerous builds"))]


def boxes(path):
    """The BOX BOUNDS header and its three lines (bounding box and tilts) of every frame of a
    dump file."""
    lines = open(path).read().splitlines()
    return [lines[i:i + 4] for i, line in enumerate(lines) if line.startswith("ITEM: BOX BOUNDS")]


def images(lmp):
    im = lammps_by_id(lmp, "image")
    return np.stack([(im & 1023) - 512, (im >> 10 & 1023) - 512, (im >> 20) - 512], axis=1)


def both(tmp_path, template):
    """Run ``template`` in LAMMPS and in mdgpu (cpu): (LAMMPS instance, Simulation, LAMMPS's
    log, mdgpu's log, LAMMPS's dump, mdgpu's dump)."""
    ld, md = str(tmp_path / "dump.lammps"), str(tmp_path / "dump.mdgpu")
    ll, ml = tmp_path / "log.lammps", tmp_path / "log.mdgpu"
    lmp = lammps_run(template.format(dump=ld), log=str(ll))
    sim = mdgpu.Simulation.from_lammps(write(tmp_path, template.format(dump=md)), backend="cpu", log=str(ml))
    sim.close()
    return lmp, sim, ll.read_text(), ml.read_text(), ld, md


def flips_in(rows, col):
    """How many times the tilt column jumped by more than half its range between rows."""
    v = np.array([float(r.split()[col]) for r in rows])
    return int((np.abs(np.diff(v)) > 0.5 * (v.max() - v.min())).sum())


def check_final(lmp, sim):
    lo, hi, xy, yz, xz = lmp.extract_box()[:5]
    np.testing.assert_allclose(sim.box.lo, lo, rtol=0, atol=1e-12)
    np.testing.assert_allclose(sim.box.hi, hi, rtol=0, atol=1e-12)
    for ours, ref in ((sim.box.xy, xy), (sim.box.yz, yz), (sim.box.xz, xz)):
        assert abs(ours - ref) <= 1e-12
    np.testing.assert_array_equal(sim.state.image[np.argsort(sim.state.ids)], images(lmp))
    np.testing.assert_allclose(sim.positions, lammps_by_id(lmp, "x"), rtol=0, atol=1e-8)


@pytest.mark.parametrize("template,cols,nflips,rows,frames", [
    (SLLOD, (8,), 3, 33, 13), (XZYZ, (8, 9), 3, 31, 13), (NPT, (5,), 1, 16, 7), (NPT_YZ, (6, 7), 2, 16, 7)],
    ids=["xy-sllod", "xz-yz", "npt-tri", "npt-yz"])
def test_flips_match_lammps(tmp_path, template, cols, nflips, rows, frames):
    """xy-sllod: the first flip is planned at the last step of a run and done at the first
    step of the next (whose deformation runs from step 0: start 0)."""
    lmp, sim, lt, mt, ld, md = both(tmp_path, template)
    ref, ours = thermo_rows(lt), thermo_rows(mt)
    assert len(ref) == len(ours) == rows
    assert ours == ref
    assert sum(flips_in(ref, c) for c in cols) == nflips  # the input does flip
    # npt's box differs from LAMMPS's in the last bits (the barostat's rounding), which can move a
    # displacement-triggered build by a step late in a run, flip or not; deform's box is exact
    if template not in (NPT, NPT_YZ):
        assert builds(mt) == builds(lt)
    ref_boxes, our_boxes = boxes(ld), boxes(md)
    assert len(ref_boxes) == len(our_boxes) == frames
    for a, b in zip(our_boxes, ref_boxes):
        assert a[0] == b[0]
        np.testing.assert_allclose(np.loadtxt(a[1:]), np.loadtxt(b[1:]), rtol=0, atol=1e-12)
    check_final(lmp, sim)
    lmp.close()


def test_non_periodic_x_never_flips_as_lammps(tmp_path):
    """x fixed: LAMMPS tilts xy past half of x's length without flipping."""
    text = HEAD.format(tilt="0 0 0", bnd="f p p", where="region inner", t=0.5).replace(
        "create_atoms", "region          inner block 1 3 INF INF INF INF\ncreate_atoms") + """
fix             1 all nve
fix             2 all deform 1 xy erate 1.0 remap x
thermo_style    custom step temp pe etotal press xy
thermo          10
run             150
"""
    lmp = lammps_run(text, log=str(tmp_path / "log.lammps"))
    sim = mdgpu.Simulation.from_lammps(write(tmp_path, text), backend="cpu", log=str(tmp_path / "log.mdgpu"))
    sim.close()
    ref = thermo_rows((tmp_path / "log.lammps").read_text())
    assert len(ref) == 16 and thermo_rows((tmp_path / "log.mdgpu").read_text()) == ref
    assert sim.box.xy > 0.5 * sim.box.lengths[0]
    check_final(lmp, sim)
    lmp.close()


SMALL = HEAD.replace("0 4 0 4 0 4", "0 3 0 3 0 3").format(tilt="1.45 0 0", bnd="p p p", where="box", t=1.0) + """
fix             1 all nve
fix             2 all deform 1 xy erate 0.5 remap x
thermo_style    custom step temp pe etotal press xy
thermo          5
run             10
"""


def test_reference_backend_flips_as_cpu(tmp_path):
    """xy starts just below half of x's length and flips at step 8: both host backends flip
    through their own box_flip and agree; the cpu rows are LAMMPS's."""
    a = mdgpu.Simulation.from_lammps(write(tmp_path, SMALL), backend="reference")
    b = mdgpu.Simulation.from_lammps(write(tmp_path, SMALL), backend="cpu", log=str(tmp_path / "log.mdgpu"))
    b.close()
    lammps_run(SMALL, log=str(tmp_path / "log.lammps")).close()
    ref = thermo_rows((tmp_path / "log.lammps").read_text())
    assert thermo_rows((tmp_path / "log.mdgpu").read_text()) == ref
    assert float(ref[0].split()[-1]) > 0 > float(ref[-1].split()[-1])  # it flipped
    assert abs(a.box.xy - b.box.xy) <= 1e-12

    def unwrapped(sim):  # the reference backend wraps only at its (forced) builds
        st = sim.state
        return st.unwrapped()[np.argsort(st.ids)]
    np.testing.assert_allclose(unwrapped(a), unwrapped(b), rtol=0, atol=1e-9)
    np.testing.assert_allclose(a.velocities, b.velocities, rtol=0, atol=1e-9)


@pytest.mark.parametrize("template,message", [
    (SMALL, "fix deform flip is not supported on the cpu backend yet; use flip no"),
    (NPT.replace("dump            1 all atom 25 {dump}\n", ""),
     "fix npt flipping a tilted box is not supported on the cpu backend yet (the tilt passed 0.6 box lengths; "
     "use flip no)"),
])
def test_backend_without_box_flip_refuses(tmp_path, monkeypatch, template, message):
    """The path of a backend with no Backend.box_flip (the cuda backend's, were it to run a
    tilted box): a one-line refusal at the flip, not a wrong box."""
    monkeypatch.setattr(CPUBackend, "box_flip", Backend.box_flip, raising=False)
    with pytest.raises(NotSupportedError) as err:
        mdgpu.Simulation.from_lammps(write(tmp_path, template), backend="cpu")
    assert str(err.value).endswith(message), str(err.value)


REFUSE = HEAD.format(tilt="0 0 0", bnd="p p p", where="box", t=1.0) + "fix 1 all nve\n"


@pytest.mark.parametrize("text,message", [
    (REFUSE.replace("prism 0 4 0 4 0 4 0 0 0", "block 0 4 0 4 0 4") + "fix 2 all deform 1 xy erate 0.1\n",
     "Fix deform tilt factors require triclinic box"),
    (REFUSE + "fix 2 all deform 1 xy erate 0.1 flip maybe\n",
     "Expected boolean parameter instead of 'maybe' in input script or data file"),
    (REFUSE.replace("fix 1 all nve\n", "") + "fix 2 all npt temp 1 1 0.5 tri 1 1 1 flip maybe\n",
     "Expected boolean parameter instead of 'maybe' in input script or data file"),
    (REFUSE + "variable a equal 0.1*step\nvariable b equal 0.1\n"
     "fix 2 all deform 1 yz variable v_a v_b xy erate 0.1\nrun 10\n",
     "Fix deform cannot use yz variable with xy"),
    (REFUSE + "fix 2 all deform 1 yz erate 2.0 xy erate 0.1\nrun 200\n",
     "Fix deform is changing yz too much with xy"),
])
def test_refusals_match_lammps(tmp_path, text, message):
    err = script_error(write(tmp_path, text))
    assert err.endswith(message), err
    with pytest.raises(Exception) as lerr:
        lammps_run(text)
    assert message in str(lerr.value), str(lerr.value)
