"""Atom-style variables, fix store/state, compute pair/local and dump local against LAMMPS (the
lammps module, same process): the printed thermo rows of inputs/in.atom_variables, its fix
ave/chunk file, its dump custom values (1e-10) and the pair/local rows; LAMMPS's refusals as
the same one-line errors. The cuda backend under the CUDA simulator against cpu:
cuda_sim_vars.py, run by test_cuda_simulator.py (it runs every tests/cuda_sim_*.py)."""
import os

import numpy as np
import pytest

import mdgpu
from conftest import INPUTS, lammps_run, script_error, write
from test_lammps_agreement import _thermo_rows


def _run_both(tmp_path, monkeypatch, text):
    out = {}
    for who in ("lammps", "mdgpu"):
        d = tmp_path / who
        d.mkdir()
        monkeypatch.chdir(d)
        log = str(d / "log.txt")
        if who == "lammps":
            lmp = lammps_run(text, log=log)
            from lammps import LMP_STYLE_LOCAL, LMP_TYPE_ARRAY
            local = np.array(lmp.numpy.extract_compute("pl", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY), copy=True)
            lmp.close()
        else:
            sim = mdgpu.Simulation.from_lammps(write(d, text), backend="cpu", log=log)
            local = np.array(sim.computes["pl"].local(sim))
            sim.close()
        out[who] = (_thermo_rows(open(log).read()), local)
    return out["lammps"], out["mdgpu"]


def _frames(text):
    """Numbers of each dump frame's atom lines (lists of rows)."""
    frames, rows, on = [], None, False
    for line in text.splitlines():
        if line.startswith("ITEM: TIMESTEP"):
            rows = []
            frames.append(rows)
            on = False
        elif line.startswith(("ITEM: ATOMS", "ITEM: ENTRIES")):
            on = True
        elif line.startswith("ITEM:"):
            on = False
        elif on:
            rows.append([float(w) for w in line.split()])
    return [np.array(f) for f in frames]


def _pair_rows(rows):
    """Pair/local rows as a set: i/j orientation (the sign of fx fy fz) and row order are
    neighbour-list order, not physics; sorted by every column (distance first)."""
    r = np.array(rows, dtype=float).copy()
    r[:, 3:] = np.abs(r[:, 3:])
    return r[np.lexsort(r.T[::-1])]


def test_atom_variables_input_equals_lammps(tmp_path, monkeypatch):
    text = open(os.path.join(INPUTS, "in.atom_variables")).read()
    (ref, lref), (ours, lours) = _run_both(tmp_path, monkeypatch, text)
    assert len(ref) == 12  # header + steps 0, 10, ..., 100
    assert ours == ref
    lmp, our = tmp_path / "lammps", tmp_path / "mdgpu"
    profile = (lmp / "profile.vars.txt").read_text()
    assert profile.count("\n") > 20  # 5 blocks of 4 layers
    assert (our / "profile.vars.txt").read_text() == profile
    ref_dump, our_dump = _frames((lmp / "dump.vars.lammpstrj").read_text()), _frames((our / "dump.vars.lammpstrj").read_text())
    assert len(ref_dump) == 6 and len(our_dump) == 6
    for a, b in zip(ref_dump, our_dump):
        assert a.shape == (256, 10)
        np.testing.assert_allclose(b, a, rtol=1e-10, atol=1e-10)
    # the pair/local values at the last step, and every dump local frame (%g digits)
    assert lref.shape[0] > 5000 and lours.shape == lref.shape
    np.testing.assert_allclose(_pair_rows(lours), _pair_rows(lref), rtol=1e-10, atol=1e-10)
    ref_local = (lmp / "dump.pairs.local").read_text()
    our_local = (our / "dump.pairs.local").read_text()
    assert our_local.splitlines()[:9] == ref_local.splitlines()[:9]  # header in LAMMPS's format
    fa, fb = _frames(ref_local), _frames(our_local)
    assert len(fa) == 3 and len(fb) == 3
    for a, b in zip(fa, fb):
        assert a.shape == b.shape
        np.testing.assert_allclose(_pair_rows(b), _pair_rows(a), rtol=1e-5, atol=1e-5)


HEAD = """units lj
atom_style atomic
lattice fcc 0.8442
region b block 0 2 0 2 0 2
create_box 1 b
create_atoms 1 box
mass 1 1.0
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0
velocity all create 1.0 87287 loop geom
fix 1 all nve
compute pe all pe/atom
compute st all stress/atom NULL
"""
REFUSALS = [  # (script after HEAD, LAMMPS's message)
    ('variable a equal v_a\nprint "${a}"', "Variable a: has a circular dependency"),
    ('variable b equal v_c\nvariable c equal v_b+1\nprint "${b}"', "Variable b: has a circular dependency"),
    ('variable a equal x\nprint "${a}"', "Atom vector in equal-style variable formula"),
    ('variable a equal x[1]\nprint "${a}"', "Indexed per-atom vector in variable formula without atom map"),
    ('variable a atom x\nvariable b equal v_a\nprint "${b}"', "Variable a: Atom-style variable in equal-style variable formula"),
    ('variable a atom x\nvariable b vector v_a\nprint "${b}"', "Variable a: Atom-style variable in vector-style variable formula"),
    ('variable a atom x\nvariable b equal v_a[2]\nprint "${b}"', "Indexed per-atom vector in variable formula without atom map"),
    ('variable a atom x\nprint "${a}"', "Substitution for illegal variable a"),
    ('variable a equal c_pe\nprint "${a}"', "Variable a: Mismatched compute in variable formula"),
    ('variable a equal gmask(all)\nprint "${a}"', "Variable a: Gmask function in equal-style variable formula"),
    ("variable a atom c_pe[1]\ncompute r all reduce sum v_a\nthermo_style custom step c_r\nrun 0",
     "Variable a: Mismatched compute in variable formula"),
    ("variable a atom c_st[7]\ncompute r all reduce sum v_a\nthermo_style custom step c_r\nrun 0",
     "Variable a: Variable formula compute array is accessed out-of-range"),
    ("variable a atom q\ncompute r all reduce sum v_a\nthermo_style custom step c_r\nrun 0",
     "Variable uses atom property 'q' that isn't allocated"),
    ("variable a equal 1\ncompute r all reduce sum v_a", "Compute reduce variable a is not atom-style variable"),
    ("compute r all reduce sum v_nope", "Variable name nope for compute reduce does not exist"),
    ("variable a equal 1\nfix s all store/state 0 v_a", "Fix store/state variable a is not atom-style variable"),
    ("fix s all store/state 0 c_nope", "Compute ID nope for fix store/state does not exist"),
    ("fix s all store/state 0 c_st", "Fix store/state compute st does not calculate per-atom vector"),
    ("fix s all store/state 0 c_pe[1]", "Fix store/state compute pe does not calculate per-atom array"),
    ("variable a equal 1\nfix s all ave/atom 1 1 1 v_a", "Fix ave/atom variable a is not atom-style variable"),
    ("variable a equal 1\ndump d all custom 1 d.txt id v_a\nrun 0", "Dump custom variable a is not atom-style variable"),
    ("dump d all local 1 d.txt c_pe", "Dump local compute pe does not compute local info"),
    ("variable a equal 1\nset atom 1 vx v_a", "Variable v_a for set command is invalid style"),
    ("variable a atom vx\nthermo_style custom step v_a\nrun 0", "Thermo custom variable a is not an equal-style variable"),
    ("variable a string 1\nvelocity all set v_a 0 0", "Variable for velocity set is invalid style"),
]


@pytest.mark.parametrize("text,message", REFUSALS, ids=[m[:50] for _, m in REFUSALS])
def test_refusals_are_lammps_one_liners(tmp_path, monkeypatch, text, message):
    monkeypatch.chdir(tmp_path)
    got = script_error(write(tmp_path, HEAD + text + "\n"))
    assert got.endswith(message) and "\n" not in got, got
    with pytest.raises(Exception) as err:  # LAMMPS refuses it with the same words
        lammps_run(HEAD + text + "\n").close()
    assert message in str(err.value), str(err.value)


def test_store_state_once_and_every_n_with_com(tmp_path, monkeypatch):
    """store/state 0 keeps the definition-time positions; N = 5 restores every 5 steps;
    com yes stores positions about the group's centre of mass (their mass-weighted sum is 0)."""
    monkeypatch.chdir(tmp_path)
    sim = mdgpu.Simulation.from_lammps(write(tmp_path, HEAD + """
fix s0 all store/state 0 x vx
fix s5 all store/state 5 xu yu zu com yes
run 7
"""), backend="cpu")
    st = sim.state
    ref = lammps_run(HEAD + "run 0\n")
    from conftest import lammps_by_id
    x0 = lammps_by_id(ref, "x")
    ref.close()
    order = np.argsort(st.ids)
    s0 = sim.fixes[1].peratom(sim)[order]
    np.testing.assert_allclose(s0[:, 0], x0[:, 0], rtol=0, atol=1e-12)
    s5 = sim.fixes[2].peratom(sim)
    assert np.abs(s5).max() > 0.5
    np.testing.assert_allclose(s5.sum(axis=0), 0.0, atol=1e-10)
    assert not np.allclose(s0[:, 0], s5[order, 0])


def test_set_and_velocity_with_atom_variables_equal_lammps(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    text = HEAD + """region r block INF INF INF INF INF 1.0
variable vx0 atom 0.1*id+rmask(r)-grmask(all,r)*0.5
variable shift atom x+0.01*type
variable c equal 0.5
set group all x v_shift
velocity all set v_vx0 v_c NULL
run 0
"""
    sim = mdgpu.Simulation.from_lammps(write(tmp_path, text), backend="cpu")
    ref = lammps_run(text)
    from conftest import lammps_by_id
    order = np.argsort(sim.state.ids)
    np.testing.assert_allclose(sim.state.v[order], lammps_by_id(ref, "v"), rtol=0, atol=1e-12)
    np.testing.assert_allclose(sim.state.x[order], lammps_by_id(ref, "x"), rtol=0, atol=1e-12)
    ref.close()
