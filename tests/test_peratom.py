"""Per-atom energy and virial (backends), the per-atom computes, msd and vacf, and dump custom
c_ columns, against the reference backend and LAMMPS (the lammps module, same process), the
identities that tie them to thermo, and the cost rule (no per-atom tally nobody reads)."""
import os
import subprocess
import sys

import numpy as np
import pytest

import mdgpu
from conftest import lammps_run
from mdgpu.backends.cpu.backend import CPUBackend
from mdgpu.styles import load

HERE = os.path.dirname(os.path.abspath(__file__))

# Two-type LJ liquid (30 % type 2, own epsilon/sigma/cutoff), a 4 x 3 x 5 fcc box.
LIQUID = """
units lj
atom_style atomic
lattice fcc 0.8442
region box block 0 4 0 3 0 5
create_box 2 box
create_atoms 1 box
set type 1 type/fraction 2 0.3 4321
mass 1 1.0
mass 2 1.7
velocity all create 1.3 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0
pair_coeff 2 2 0.8 1.1 2.2
pair_coeff 1 2 0.9 1.05
neighbor 0.3 bin
neigh_modify every 2 delay 0 check yes
fix 1 all nve
thermo 50
"""

# 2-D: 70 atoms of two types in a 12 x 10 sheet.
SHEET = """
units lj
dimension 2
atom_style atomic
region box block 0 12 0 10 -0.5 0.5 units box
create_box 2 box
create_atoms 1 random 50 4321 NULL overlap 1.0 maxtry 100 units box
create_atoms 2 random 20 8765 NULL overlap 1.0 maxtry 100 units box
mass * 1.0
velocity all create 1.0 87287 loop geom
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0
pair_coeff 2 2 0.7 1.1
neighbor 0.3 bin
neigh_modify every 1 delay 0 check yes
fix 1 all nve
fix 2 all enforce2d
thermo 50
"""

# boundary p p s: a slab of fcc liquid between free z faces (shrink-wrapped).
SLAB = """
units lj
atom_style atomic
boundary p p s
lattice fcc 0.8442
region box block 0 4 0 4 0 6
region slab block 0 4 0 4 1 4
create_box 2 box
create_atoms 1 region slab
set type 1 type/fraction 2 0.4 777
mass 1 1.0
mass 2 1.3
velocity all create 0.9 87287 loop geom
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0
pair_coeff 1 2 0.8 1.05
neighbor 0.3 bin
neigh_modify every 1 delay 0 check yes
fix 1 all nve
thermo 50
"""

CASES = {"liquid": LIQUID, "sheet": SHEET, "slab": SLAB}
FLOAT = "dump_modify {d} format float %20.15g sort id\n"


def add_computes(sim, lines):
    """Define computes ``ID GROUP STYLE ARGS`` on ``sim`` (through each style's from_args)."""
    styles = load("compute")
    for line in lines:
        w = line.split()
        sim.computes[w[0]] = styles[w[2]].from_args(w[0], w[1], sim.groups.bit(w[1]), w[3:], sim)


def mdgpu_with(setup, computes, rest, backend="cpu"):
    sim = mdgpu.Simulation.from_string(setup, backend=backend)
    add_computes(sim, computes)
    sim.commands_string(rest)
    return sim


def lammps_with(setup, computes, rest):
    return lammps_run(setup + "".join(f"compute {c}\n" for c in computes) + rest)


def lmp_peratom(lmp, cid, cols=0):
    from lammps import LMP_STYLE_ATOM, LMP_TYPE_ARRAY, LMP_TYPE_VECTOR
    n = lmp.extract_setting("nlocal")
    ids = lmp.numpy.extract_atom("id")[:n].copy()
    kind = LMP_TYPE_ARRAY if cols else LMP_TYPE_VECTOR
    vals = np.array(lmp.numpy.extract_compute(cid, LMP_STYLE_ATOM, kind)[:n], dtype=float)
    return vals[np.argsort(ids)]


def lmp_vector(lmp, cid, size):
    from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR
    return np.array(lmp.numpy.extract_compute(cid, LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR)[:size], dtype=float)


def md_peratom(sim, cid):
    return sim.computes[cid].peratom(sim)[np.argsort(sim.state.ids)]


def dump_frames(path):
    """{step: rows (ATOMS lines as floats)} of a dump custom file."""
    frames, lines = {}, open(path).read().split("\n")
    k = 0
    while k < len(lines) and lines[k].startswith("ITEM: TIMESTEP"):
        step, n = int(lines[k + 1]), int(lines[k + 3])
        frames[step] = np.array([[float(v) for v in ln.split()] for ln in lines[k + 9:k + 9 + n]]).reshape(n, -1)
        k += 9 + n
    return frames


# --- backends: per-atom tallies against the reference backend and LAMMPS --------------------
PERATOM = ["pe all pe/atom", "st all stress/atom NULL virial"]
TALLY_DUMP = "dump d all custom 25 {path} id c_pe c_st[1] c_st[2] c_st[3] c_st[4] c_st[5] c_st[6]\n"


@pytest.mark.parametrize("case", sorted(CASES))
def test_eatom_vatom_match_reference_and_lammps(tmp_path, case):
    """After 50 steps: every backend's per-atom energy and virial (pe/atom, the virial part of
    stress/atom) equal the reference backend's and LAMMPS's, by atom id, to 1e-10."""
    rest = TALLY_DUMP.format(path=tmp_path / "d") + "run 50\n"
    lmp = lammps_with(CASES[case], PERATOM, rest)
    want_e, want_s = lmp_peratom(lmp, "pe"), lmp_peratom(lmp, "st", 6)
    assert np.abs(want_e).max() > 0.5 and np.abs(want_s).max() > 0.5
    got = {}
    for backend in ("reference", "cpu"):
        sim = mdgpu_with(CASES[case], PERATOM, rest, backend)
        got[backend] = md_peratom(sim, "pe"), md_peratom(sim, "st")
        np.testing.assert_allclose(got[backend][0], want_e, rtol=0, atol=1e-10)
        np.testing.assert_allclose(got[backend][1], want_s, rtol=0, atol=1e-10)
    np.testing.assert_allclose(got["cpu"][0], got["reference"][0], rtol=0, atol=1e-11)
    np.testing.assert_allclose(got["cpu"][1], got["reference"][1], rtol=0, atol=1e-11)


@pytest.mark.parametrize("precision", ["double", "mixed", "single"])
@pytest.mark.parametrize("ntypes", [1, 2])
def test_cpu_tally_leaves_forces_and_sums_bit_identical(precision, ntypes):
    """A step that tallies per atom moves the atoms exactly as one that does not: forces,
    energy and virial are the same bits (the tally is a second pass), and the per-atom sums
    give the totals."""
    sys.path.insert(0, HERE)
    from lj_systems import copy_state, fcc, lj_params, make_state
    from mdgpu.backends import make_backend
    rng = np.random.default_rng(5)
    x = fcc((3, 3, 4), 1.6, 0.05, rng)
    st = make_state([4.8, 4.8, 6.4], x, rng.integers(1, ntypes + 1, len(x)), ntypes)
    be = make_backend("cpu", precision)
    st = copy_state(st)
    st.f = np.zeros_like(st.x)
    be.attach(st, lj_params(ntypes).tables(), 0.3)
    be.build_neighbors(st)
    plain = be.compute_forces(st, True, True)
    f_plain = st.f.copy()
    tallied = be.compute_forces(st, True, True, peratom=True)
    assert plain.eatom is None and tallied.eatom.shape == (len(x),) and tallied.vatom.shape == (len(x), 6)
    assert np.array_equal(st.f, f_plain)
    assert tallied.energy == plain.energy and np.array_equal(tallied.virial, plain.virial)
    rel = 1e-12 if precision == "double" else 1e-5
    assert tallied.eatom.sum() == pytest.approx(plain.energy, rel=rel)
    np.testing.assert_allclose(tallied.vatom.sum(axis=0), plain.virial, rtol=rel, atol=rel * np.abs(plain.virial).max())


@pytest.mark.parametrize("case", sorted(CASES))
def test_sums_give_thermo_pe_and_pressure(tmp_path, case):
    """sum pe/atom = the pair energy thermo prints (no tail); sum of the stress/atom traces =
    -press * V * dim (LAMMPS's identity: kinetic plus virial parts)."""
    computes = ["pe all pe/atom", "st all stress/atom NULL"]
    rest = ("thermo_style custom step pe press vol\nthermo_modify norm no\n"
            + TALLY_DUMP.format(path=tmp_path / "d") + "run 50\n")
    sim = mdgpu_with(CASES[case], computes, rest)
    dim = sim.state.box.dimension
    pe, press, vol = sim.thermo["PotEng"][-1], sim.thermo["Press"][-1], sim.thermo["Volume"][-1]
    s = md_peratom(sim, "st")
    assert md_peratom(sim, "pe").sum() == pytest.approx(pe, rel=1e-12)
    assert s[:, :dim].sum() == pytest.approx(-press * vol * dim, rel=1e-11)
    if dim == 2:
        assert np.abs(s[:, 2]).max() == 0.0


# --- each compute against LAMMPS on a 100-step run --------------------------------------------
REGIONS = "region low block INF INF INF INF INF 2.5\ngroup low region low\n"
COMPUTES = [
    "pe all pe/atom",
    "pe2 low pe/atom pair",
    "st all stress/atom NULL",
    "stke all stress/atom NULL ke",
    "ke low ke/atom",
    "prop all property/atom id type mass x y z xu yu zu ix iy iz vx vy vz fx fy fz",
    "propv low property/atom vy",
    "disp all displace/atom",
    "coord all coord/atom cutoff 1.5",
    "coord2 low coord/atom cutoff 2.0 group low 1 2 *",
]
COLS = {"st": 6, "stke": 6, "prop": 19, "disp": 4, "coord2": 3}


def test_per_atom_computes_equal_lammps(tmp_path):
    rest = "dump d all custom 50 {} id c_pe c_pe2 c_st[1] c_stke[1]\nrun 100\n".format(tmp_path / "d")
    lmp = lammps_with(LIQUID + REGIONS, COMPUTES, rest)
    sim = mdgpu_with(LIQUID + REGIONS, COMPUTES, rest)
    for line in COMPUTES:
        cid = line.split()[0]
        want = lmp_peratom(lmp, cid, COLS.get(cid, 0))
        got = md_peratom(sim, cid)
        assert got.shape == want.shape, cid
        assert np.abs(want).max() > 0, cid
        np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-10, err_msg=cid)
    assert (md_peratom(sim, "prop")[:, 9:12] != 0).any()  # some atoms did cross the box
    low = md_peratom(sim, "ke") > 0
    assert 0 < low.sum() < sim.state.natoms  # the group really is a part


@pytest.mark.parametrize("options", ["", "com yes", "average yes", "com yes average yes"])
def test_msd_and_vacf_equal_lammps(options):
    """Five invocations 20 steps apart (average yes updates its reference at each)."""
    computes = [f"msd all msd {options}".strip(), "msdl low msd", "vacf all vacf", "vacfl low vacf"]
    text = LIQUID + REGIONS + "velocity low set 0.5 NULL NULL sum yes\n"
    lmp = lammps_with(text, computes, "")
    sim = mdgpu_with(text, computes, "")
    for _ in range(5):
        lmp.command("run 20")
        sim.commands_string("run 20")
        for cid in ("msd", "msdl", "vacf", "vacfl"):
            np.testing.assert_allclose(sim.computes[cid].vector(sim), lmp_vector(lmp, cid, 4), rtol=1e-10,
                                       atol=1e-12, err_msg=cid)
    assert sim.computes["msd"].vector(sim)[3] > 0.01


# --- dump custom --------------------------------------------------------------------------
def test_dump_custom_columns_equal_lammps_dump(tmp_path):
    """c_ID and c_ID[i] columns, dump_modify every / first / thresh: same frames and values."""
    computes = ["pe all pe/atom", "st all stress/atom NULL", "ke all ke/atom", "disp all displace/atom"]
    rest = ("run 10\n"
            "dump a all custom 20 {a} id type c_pe c_st[1] c_st[6] c_ke c_disp[4]\n" + FLOAT.format(d="a") +
            "dump b all custom 7 {b} id c_pe c_st[*]\n" + FLOAT.format(d="b") +
            "dump_modify b every 30 first yes thresh c_pe < -5.5 thresh type == 1\n"
            "run 100\n")
    paths = {}
    for who in ("lammps", "mdgpu"):
        p = {k: tmp_path / f"{who}.{k}" for k in "ab"}
        text = rest.format(**p)
        if who == "lammps":
            lammps_with(LIQUID, computes, text).close()
        else:
            mdgpu_with(LIQUID, computes, text).close()
        paths[who] = p
    for k, steps in (("a", [20, 40, 60, 80, 100]), ("b", [10, 30, 60, 90])):
        want, got = dump_frames(paths["lammps"][k]), dump_frames(paths["mdgpu"][k])
        assert sorted(want) == sorted(got) == steps, k
        for step in steps:
            assert got[step].shape == want[step].shape, (k, step)
            np.testing.assert_allclose(got[step], want[step], rtol=1e-10, atol=1e-10)
    header = open(paths["mdgpu"]["b"]).read().split("\n")[8]
    assert header == "ITEM: ATOMS id c_pe c_st[1] c_st[2] c_st[3] c_st[4] c_st[5] c_st[6]"
    assert 0 < len(dump_frames(paths["mdgpu"]["b"])[30]) < 240  # thresh kept some atoms


# --- the cost rule ----------------------------------------------------------------------------
def count_peratom_calls(monkeypatch):
    calls = []
    real = CPUBackend.compute_forces

    def counting(self, state, energy, virial, peratom=False):
        calls.append(peratom)
        return real(self, state, energy, virial, peratom=peratom)
    monkeypatch.setattr(CPUBackend, "compute_forces", counting)
    return calls


def test_unread_pe_atom_costs_nothing(monkeypatch):
    """thermo prints step and temp only; pe/atom and stress/atom are defined but nobody reads
    them: no force evaluation tallies per atom."""
    # With compiled segments on (the default) quiet steps never reach compute_forces: the run's
    # own tallies say no evaluation was per-atom.
    sim = mdgpu_with(LIQUID, PERATOM, "thermo_style custom step temp\nthermo 10\nrun 60\n")
    assert sim.stats.force_evals == 61 and sim.stats.peratom_evals == 0
    # Step by step (segments off), every one of the 61 evaluations is seen and none tallies.
    from mdgpu.backends.cpu import segments
    monkeypatch.setattr(segments, "ENABLED", False)
    calls = count_peratom_calls(monkeypatch)
    mdgpu_with(LIQUID, PERATOM, "thermo_style custom step temp\nthermo 10\nrun 60\n")
    assert len(calls) == 61 and not any(calls)


def test_dump_tallies_on_its_own_steps_only(tmp_path, monkeypatch):
    sim = mdgpu_with(LIQUID, PERATOM, "thermo_style custom step temp\n"
                     + TALLY_DUMP.format(path=tmp_path / "d") + "run 60\n")
    assert sim.stats.peratom_evals == 3  # compiled segments on: the dump's steps only
    from mdgpu.backends.cpu import segments
    monkeypatch.setattr(segments, "ENABLED", False)
    calls = count_peratom_calls(monkeypatch)
    sim = mdgpu_with(LIQUID, PERATOM, "thermo_style custom step temp\n"
                     + TALLY_DUMP.format(path=tmp_path / "d2") + "run 60\n")
    assert [k for k, p in enumerate(calls) if p] == [0, 25, 50]
    assert sim.step == 60


# --- refusals ------------------------------------------------------------------------------
def test_refusals(tmp_path):
    sim = mdgpu_with(LIQUID, PERATOM, "run 0\n")
    sim.step += 1  # a step whose forces nobody tallied per atom
    with pytest.raises(mdgpu.MdgpuError, match="^Per-atom energy was not tallied on needed timestep$"):
        sim.computes["pe"].peratom(sim)
    for fields, message in (("c_nope", "Could not find dump custom compute ID: nope"),
                            ("c_st", "Dump custom compute st does not calculate per-atom vector"),
                            ("c_pe[1]", "Dump custom compute pe does not calculate per-atom array"),
                            ("c_st[7]", "Dump custom compute st vector is accessed out-of-range")):
        with pytest.raises(mdgpu.MdgpuError) as err:
            sim.commands_string(f"dump x all custom 10 {tmp_path / 'x'} id {fields}")
        assert str(err.value).endswith(message)
    with pytest.raises(mdgpu.MdgpuError) as err:
        add_computes(sim, ["c all coord/atom cutoff 2.6"])
        sim.commands_string("run 0")
    assert str(err.value).endswith("Compute coord/atom cutoff is longer than pairwise cutoff")


