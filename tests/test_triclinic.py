"""Triclinic boxes against LAMMPS in the same process: the first 100 printed rows of a prism
made from a lattice, a triclinic data file and a change_box tilt with remap; per-atom forces
by id in tilted boxes (strong tilt, a box thinner than the cutoff); write_data -> read_data;
the dump's BOX BOUNDS lines; thermo cell keywords; LAMMPS's refusals and warnings; the
reference backend against cpu; the Box's lamda maps, wrapping and minimum image."""
import itertools
import os

import numpy as np
import pytest

import mdgpu
from conftest import INPUTS, lammps_by_id, lammps_run, mdgpu_run, script_error, write
from mdgpu.state import Box, State


def thermo_rows(text):
    out, on = [], False
    for line in text.splitlines():
        if line.lstrip().startswith("Step"):
            on = True
            continue
        if line.startswith("Loop time"):
            on = False
        if on:
            out.append(line)
    return out


@pytest.mark.parametrize("name", ["in.triclinic", "in.triclinic_data", "in.triclinic_change_box"])
def test_rows_match_lammps(tmp_path, monkeypatch, name):
    monkeypatch.chdir(INPUTS)  # read_data names its file relative to the input
    text = open(os.path.join(INPUTS, name)).read()
    lammps_run(text, log=str(tmp_path / "log.lammps")).close()
    mdgpu.Simulation.from_lammps(os.path.join(INPUTS, name), backend="cpu", log=str(tmp_path / "log.mdgpu")).close()
    ref = thermo_rows(open(tmp_path / "log.lammps").read())
    ours = thermo_rows(open(tmp_path / "log.mdgpu").read())
    assert len(ref) == len(ours) > 100
    assert ours[:100] == ref[:100]
    assert ours == ref


FORCES = """
units lj
lattice fcc 0.8
region box prism 0 {n} 0 {n} 0 {n} {xy} {xz} {yz}
create_box 2 box
create_atoms 1 box basis 3 2
mass * 1.0
displace_atoms all random 0.05 0.05 0.05 8123
pair_style lj/cut {cut}
pair_coeff * * 1.0 1.0
pair_coeff 1 2 1.1 0.95 {cut2}
thermo_style custom step pe press pxx pyy pzz pxy pxz pyz vol xy xz yz cella cellb cellc cellalpha cellbeta cellgamma
run 0
"""


@pytest.mark.parametrize("n,xy,xz,yz,cut,cut2", [
    (4, 0.7, 0.4, -0.3, 2.5, 2.0),
    (4, 3.1, -2.6, 1.9, 2.5, 2.2),   # skew beyond half a length: LAMMPS only warns
    (2, 0.9, -0.7, 0.8, 3.6, 3.0),   # cutoff longer than half the perpendicular widths
])
def test_forces_and_row_match_lammps_by_id(tmp_path, n, xy, xz, yz, cut, cut2):
    text = FORCES.format(n=n, xy=xy, xz=xz, yz=yz, cut=cut, cut2=cut2)
    lmp = lammps_run(text, log=str(tmp_path / "log.lammps"))
    f_ref = lammps_by_id(lmp, "f")
    x_ref = lammps_by_id(lmp, "x")
    lmp.close()
    for backend in ("cpu", "reference"):
        sim = mdgpu_run(tmp_path, text, backend=backend, log=str(tmp_path / "log.mdgpu"))
        assert sim.state.natoms == len(f_ref)
        np.testing.assert_allclose(sim.positions, x_ref, rtol=0, atol=1e-12)
        np.testing.assert_allclose(sim.forces, f_ref, rtol=0, atol=1e-10)
        sim.close()
        ref = thermo_rows(open(tmp_path / "log.lammps").read())
        ours = thermo_rows(open(tmp_path / "log.mdgpu").read())
        assert ours == ref and len(ref) == 1


def test_write_data_read_data_round_trip(tmp_path, monkeypatch):
    text = open(os.path.join(INPUTS, "in.triclinic")).read().replace("${steps}", "60")
    text += "write_data data.out\n"
    monkeypatch.chdir(tmp_path)
    a = mdgpu_run(tmp_path, text)
    head = open(tmp_path / "data.out").read().splitlines()[:10]
    box = a.box
    assert f"{box.xy!r} {box.xz!r} {box.yz!r} xy xz yz" in head
    b = mdgpu_run(tmp_path, "units lj\npair_style lj/cut 2.5\nread_data data.out\n")
    assert b.box.triclinic and (b.box.xy, b.box.xz, b.box.yz) == (box.xy, box.xz, box.yz)
    np.testing.assert_array_equal(b.box.lo, box.lo)
    np.testing.assert_array_equal(b.box.hi, box.hi)
    np.testing.assert_allclose(b.state.unwrapped()[np.argsort(b.state.ids)],
                               a.state.unwrapped()[np.argsort(a.state.ids)], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(b.velocities, a.velocities)
    # and LAMMPS reads our file to the same atoms
    lmp = lammps_run("units lj\npair_style lj/cut 2.5\nread_data data.out\n")
    np.testing.assert_allclose(lammps_by_id(lmp, "x"), b.positions, rtol=0, atol=1e-12)
    assert list(lmp.extract_box()[2:5]) == [box.xy, box.yz, box.xz]
    lmp.close()


def test_dump_box_bounds_match_lammps(tmp_path):
    text = FORCES.format(n=3, xy=-1.2, xz=0.8, yz=-0.6, cut=2.5, cut2=2.0).replace(
        "run 0", "dump 1 all custom 1 {path} id xs ys zs xu\nrun 0")
    lammps_run(text.format(path=str(tmp_path / "dump.lammps"))).close()
    mdgpu_run(tmp_path, text.format(path=str(tmp_path / "dump.mdgpu"))).close()
    ref = open(tmp_path / "dump.lammps").read().splitlines()
    ours = open(tmp_path / "dump.mdgpu").read().splitlines()
    assert ref[4] == "ITEM: BOX BOUNDS xy xz yz pp pp pp"
    assert ours[:9] == ref[:9]

    def by_id(lines):
        rows = np.array([[float(v) for v in line.split()] for line in lines[9:]])
        return rows[np.argsort(rows[:, 0])]
    np.testing.assert_allclose(by_id(ours), by_id(ref), rtol=0, atol=1e-5)


def _lammps_error(text):
    lmp = mdgpu.lammps_engine.new_lammps()
    try:
        lmp.commands_string(text)
    except Exception as exc:
        return str(exc).splitlines()[0]
    finally:
        lmp.close()
    return None


BOX = "units lj\nlattice fcc 0.8\nregion box block 0 3 0 3 0 3\ncreate_box 1 box\ncreate_atoms 1 box\n"


@pytest.mark.parametrize("text,message", [
    ("units lj\nregion box prism 4 0 0 4 0 4 0 0 0 units box\n", "Illegal region prism xlo: 4 >= xhi: 0"),
    ("units lj\nregion box prism 0 4 0 4 0 0 0 0 0 units box\n", "Illegal region prism zlo: 0 >= zhi: 0"),
    ("units lj\nregion box prism 0 INF 0 4 0 4 1 0 0 units box\n",
     "Cannot use region INF or EDGE when box does not exist"),
    ("units lj\ndimension 2\nregion box prism 0 4 0 4 -0.5 0.5 0 1 0 units box\ncreate_box 1 box\n",
     "Cannot skew triclinic box in z for 2d simulation"),
    ("units lj\nregion box prism 0 4 0 4 0 4 1 0 0 units box side out\ncreate_box 1 box\n",
     "Create_box region does not support a bounding box"),
    (BOX + "change_box all xy final 1.0\n", "Cannot change box tilt factors for orthogonal box"),
    (BOX + "change_box all triclinic xy final 1.0 ortho\n", "Cannot change box to orthogonal when tilt is non-zero"),
    (BOX + "dump 1 all atom 1 d.x\nchange_box all triclinic\n", "Cannot change box ortho/triclinic with dumps defined"),
    (BOX + "change_box all xy final\n", "Illegal change_box xy final command: missing argument(s)"),
    (BOX + "change_box all triclinic remap x\n", "Illegal change_box x command: missing argument(s)"),
    (BOX + "change_box all x foo 1\n", "Unknown change_box x argument: foo"),
    (BOX + "change_box all bogus\n", "Unknown change_box keyword: bogus"),
    (BOX + "change_box all x final 0 3 units foo\n", "Invalid change_box units argument: foo"),
    (BOX + "change_box all x final 0 3 units box x final 0 3\n", "Unknown change_box keyword: x"),
    (BOX + "change_box all x final 3 0\n", "Box bounds are invalid or missing"),
    (BOX + "change_box nogroup x final 0 3\n", "Group ID nogroup requested by change_box does not exist"),
    (BOX + "change_box all\n", "Illegal change_box command: missing argument(s)"),
    ("units lj\nchange_box all x final 0 1\n", "Change_box command before simulation box is defined"),
    ("units lj\ndimension 2\nlattice sq 0.8\nregion box block 0 4 0 4 -0.5 0.5\ncreate_box 1 box\n"
     "change_box all triclinic xz final 1\n", "Cannot change_box in xz or yz for 2d simulation"),
    ("units lj\ndimension 2\nlattice sq 0.8\nregion box block 0 4 0 4 -0.5 0.5\ncreate_box 1 box\n"
     "change_box all z final -1 1\n", "Cannot change_box in z dimension for 2d simulation"),
    ("units lj\ndimension 2\nlattice sq 0.8\nregion box block 0 4 0 4 -0.5 0.5\ncreate_box 1 box\n"
     "change_box all boundary p p f\n", "Cannot change box z boundary to non-periodic for a 2d simulation"),
])
def test_refusals_match_lammps(tmp_path, text, message):
    err = _lammps_error(text)
    assert err is not None and message in err
    assert script_error(write(tmp_path, text)).endswith(": " + message)


def test_not_supported_one_liners(tmp_path):
    assert script_error(write(tmp_path, "units lj\nboundary p p f\nlattice fcc 0.8\nregion box prism 0 3 0 3 0 3 0.5 0 0\n"
                                        "create_box 1 box\nfix w all wall/lj93 zlo EDGE 1 1 2.5\n")).endswith(
        "fix wall/lj93 in a triclinic box is not supported by mdgpu")
    assert script_error(write(tmp_path, BOX + "change_box all x volume\n")).endswith(
        "change_box volume is not supported by mdgpu")
    assert script_error(write(tmp_path, "units lj\nboundary p s p\nregion box prism 0 4 0 4 0 4 1 0 0 units box\n"
                                        "create_box 1 box\n")).endswith(
        "shrink-wrapped boundaries of a triclinic box are not supported by mdgpu")


def _screen(tmp_path, text):
    path = tmp_path / "screen.txt"
    mdgpu.Simulation.from_lammps(write(tmp_path, text), backend="cpu", log=str(path)).close()
    return open(path).read()


@pytest.mark.parametrize("boundary,warns", [("p p p", True), ("p f p", False), ("f p p", True)])
def test_skew_warning_as_lammps(tmp_path, boundary, warns):
    # |xy| > ly/2 warns only when y is periodic (current LAMMPS: no error, box tilt is gone)
    text = f"units lj\nboundary {boundary}\nregion box prism 0 4 0 4 0 4 2.1 0 0 units box\ncreate_box 1 box\n"
    lmp = lammps_run(text, log=str(tmp_path / "log.lammps"))
    lmp.close()
    ref = "WARNING: Triclinic box skew is large. LAMMPS will run inefficiently." in open(tmp_path / "log.lammps").read()
    ours = "WARNING: Triclinic box skew is large. LAMMPS will run inefficiently." in _screen(tmp_path, text)
    assert ref == ours == warns


def test_box_command_is_ignored_as_lammps(tmp_path):
    text = "units lj\nbox tilt large\n"
    lammps_run(text, log=str(tmp_path / "log.lammps")).close()
    assert "The 'box' command has been removed and will be ignored" in open(tmp_path / "log.lammps").read()
    assert "The 'box' command has been removed and will be ignored" in _screen(tmp_path, text)


SMALL = """
units lj
lattice fcc 0.8442
region box prism 0 3 0 3 0 3 0.8 -0.5 0.6
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.8 4711 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
pair_modify tail yes
fix 1 all nve
thermo 10
run 40
"""


def test_reference_backend_equals_cpu(tmp_path):
    a = mdgpu_run(tmp_path, SMALL, backend="reference")
    b = mdgpu_run(tmp_path, SMALL, backend="cpu")
    ua = a.state.unwrapped()[np.argsort(a.state.ids)]
    ub = b.state.unwrapped()[np.argsort(b.state.ids)]
    np.testing.assert_allclose(ua, ub, rtol=0, atol=1e-9)
    np.testing.assert_allclose(a.velocities, b.velocities, rtol=0, atol=1e-9)
    assert abs(a.last["epair"] - b.last["epair"]) < 1e-10
    assert abs(a.last["press"] - b.last["press"]) < 1e-10
    assert np.abs(b.state.image).max() > 0  # atoms crossed the tilted faces


def _box(tilt=(1.3, -0.8, 0.6), periodic=(True, True, True)):
    box = Box(np.array([0.5, -1.0, 2.0]), np.array([4.5, 3.0, 5.5]), periodic=periodic)
    box.xy, box.xz, box.yz = tilt
    box.triclinic = True
    return box


def test_box_lamda_maps_and_minimum_image():
    box = _box()
    rng = np.random.default_rng(7)
    lam = rng.uniform(-0.3, 1.3, size=(200, 3))
    x = box.lamda2x(lam)
    H = box.cell_matrix
    np.testing.assert_allclose(x, lam @ H + box.lo, rtol=0, atol=1e-12)
    np.testing.assert_allclose(box.x2lamda(x), lam, rtol=0, atol=1e-12)
    # minimum image: no other image of the separation is shorter
    d = rng.uniform(-6, 6, size=(200, 3))
    m = box.minimum_image(d)
    shifts = np.array(list(itertools.product(range(-2, 3), repeat=3))) @ H
    np.testing.assert_allclose(np.linalg.norm(m[:, None, :] - d[:, None, :] - shifts[None], axis=2).min(axis=1), 0,
                               atol=1e-9)  # m is an image of d
    # LAMMPS's rule: each component within half the box length along it, z then y then x
    assert np.all(np.abs(m) <= 0.5 * box.lengths * (1 + 1e-12))
    # the bounding box holds every corner
    corners = box.lamda2x(np.array(list(itertools.product((0.0, 1.0), repeat=3))))
    blo, bhi = box.bounds
    np.testing.assert_allclose(blo, corners.min(axis=0), atol=1e-12)
    np.testing.assert_allclose(bhi, corners.max(axis=0), atol=1e-12)
    assert box.volume == pytest.approx(abs(np.linalg.det(H)), rel=1e-14)


def test_wrap_keeps_unwrapped_positions():
    box = _box(periodic=(True, False, True))
    st = State(box=box, ntypes=1)
    rng = np.random.default_rng(3)
    lam = rng.uniform(-1.4, 2.4, size=(300, 3))
    lam[:, 1] = rng.uniform(0.0, 1.0, size=300)  # inside in the non-periodic dimension
    st.add_atoms(box.lamda2x(lam), 1)
    before = st.unwrapped()
    st.wrap()
    after = box.x2lamda(st.x)
    # inside [0, 1) up to the rounding of the lamda round trip (LAMMPS's too)
    assert np.all(after[:, [0, 2]] >= -1e-12) and np.all(after[:, [0, 2]] < 1.0 + 1e-12)
    assert np.all(st.image[:, 1] == 0)
    np.testing.assert_allclose(st.unwrapped(), before, rtol=0, atol=1e-12)


def test_peratom_computes_match_lammps_in_a_tilted_box():
    # coord/atom counts through the tilted images, property/atom xs/xu are lamda and unwrapped
    from test_peratom import add_computes, lmp_peratom
    setup = FORCES.format(n=3, xy=1.9, xz=-0.8, yz=0.7, cut=2.5, cut2=2.0).replace(
        "run 0", "velocity all create 1.0 77 loop geom\nfix 1 all nve\nrun 30\n")
    # LAMMPS (22 Jul 2025) counts fewer than a brute-force image sum at cutoffs near the pair
    # cutoff in a tilted box, so LAMMPS is the oracle at 2.0 and the image sum at 2.5.
    computes = ["c all coord/atom cutoff 2.0", "c5 all coord/atom cutoff 2.5", "p all property/atom xs ys zs xu yu zu",
                "p2 all property/atom x"]
    lmp = lammps_run(setup + "".join(f"compute {c}\n" for c in computes)
                     + "compute e all pe/atom\ncompute s all stress/atom NULL virial\nrun 0\n")
    sim = mdgpu.Simulation.from_string(setup, backend="cpu")
    add_computes(sim, computes)
    sim.commands_string("run 0")
    order = np.argsort(sim.state.ids)
    np.testing.assert_array_equal(sim.computes["c"].peratom(sim)[order], lmp_peratom(lmp, "c"))
    x = sim.positions
    shifts = np.array(list(itertools.product(range(-3, 4), repeat=3))) @ sim.box.cell_matrix
    d = x[:, None, None, :] - (x[None, :, None, :] + shifts[None, None, :, :])
    r = np.sqrt((d * d).sum(axis=3))
    np.testing.assert_array_equal(sim.computes["c5"].peratom(sim)[order], ((r < 2.5) & (r > 1e-9)).sum(axis=(1, 2)))
    np.testing.assert_allclose(np.asarray(sim.computes["p"].peratom(sim))[order], lmp_peratom(lmp, "p", 6),
                               rtol=0, atol=1e-10)
    # per-atom energy and virial of the backend's tally (pe/atom, stress/atom without the
    # kinetic part and the -1 sign)
    res = sim.backend.compute_forces(sim.state, True, True, peratom=True)
    np.testing.assert_allclose(res.eatom[order], lmp_peratom(lmp, "e"), rtol=0, atol=1e-10)
    np.testing.assert_allclose(-res.vatom[order], lmp_peratom(lmp, "s", 6), rtol=0, atol=1e-9)
    lmp.close()


@pytest.mark.parametrize("extra,message", [
    ("compute r all rdf 10\nrun 1\n", None),
])
def test_refusals_of_what_does_not_model_tilt(tmp_path, extra, message):
    text = SMALL.replace("fix 1 all nve\nthermo 10\nrun 40\n", "") + extra
    if message is None:  # computes are the compute-core helper's command; checked through init
        from test_peratom import add_computes
        sim = mdgpu.Simulation.from_string(SMALL.replace("run 40", "run 0"), backend="cpu")
        add_computes(sim, ["r all rdf 10"])
        with pytest.raises(mdgpu.MdgpuError) as err:
            sim.computes["r"].init(sim)
        assert str(err.value) == "compute rdf in a triclinic box is not supported by mdgpu"
        return
    assert script_error(write(tmp_path, text)).endswith(message)


def test_save_load_keeps_the_tilt_and_continues_bitwise(tmp_path):
    # tests/cuda_sim_triclinic.py runs under the simulator from test_cuda_simulator.py
    text = SMALL.replace("run 40\n", "")
    whole = mdgpu.Simulation.from_string(text, backend="cpu").run(50)
    first = mdgpu.Simulation.from_string(text, backend="cpu").run(20)
    first.save(tmp_path / "s.restart")
    resumed = mdgpu.Simulation.load(tmp_path / "s.restart", backend="cpu")
    assert resumed.box.triclinic and (resumed.box.xy, resumed.box.xz, resumed.box.yz) == (
        whole.box.xy, whole.box.xz, whole.box.yz)
    resumed.run(30)
    assert np.array_equal(resumed.positions, whole.positions)
    assert np.array_equal(resumed.velocities, whole.velocities)


def test_lattice_units_scale_tilts_as_lammps(tmp_path):
    # xy and xz scale with the x spacing, yz with the y spacing (region prism and change_box)
    text = ("units lj\nlattice sc 1.0 spacing 1 2 3\nregion box prism 0 2 0 2 0 2 1 1 1\ncreate_box 1 box\n"
            "change_box all xy delta 1 xz delta 1 yz delta 1 z scale 1.5\n")
    lammps_run(text, log=str(tmp_path / "log.lammps")).close()
    ref = [ln for ln in open(tmp_path / "log.lammps").read().splitlines() if "box = (" in ln]
    ours = [ln for ln in _screen(tmp_path, text).splitlines() if "box = (" in ln]
    assert len(ref) == 5 and ours == ref
