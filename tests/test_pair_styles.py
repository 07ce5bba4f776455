"""Pair styles through the registry: lj/smooth/linear and soft against LAMMPS (step-0 energy,
pressure, per-atom forces; printed thermo rows of a 100-step run), pair_modify before the box,
and the seam itself: a style is named only in its own module, backends name none."""
import os
import re

import numpy as np
import pytest

from conftest import lammps_by_id, lammps_run, script_error, write
import mdgpu
from mdgpu.styles import load

# Two types on one fcc lattice (left and right halves), one cross pair set explicitly in the
# lj/smooth/linear case and every cross pair mixed in the soft case.
HEAD = """
units lj
atom_style atomic
lattice fcc 0.8442
region box block 0 6 0 5 0 5
region left block 0 2.9 0 5 0 5
region right block 2.9 6 0 5 0 5
create_box 3 box
create_atoms 1 region left
create_atoms 2 region right
mass 1 1.0
mass 2 1.7
mass 3 1.0
velocity all create 1.3 4928459 loop geom
"""
STYLES = {
    "lj/smooth/linear": """
pair_style lj/smooth/linear 2.6
pair_coeff 1 1 1.0 1.0
pair_coeff 2 2 0.7 1.08 2.3
pair_coeff 3 3 0.5 0.9
pair_coeff 1 3 0.8 0.95 2.2
pair_modify mix arithmetic
""",
    "soft": """
pair_style soft 1.2
pair_coeff 1 1 8.0
pair_coeff 2 2 3.0 1.1
pair_coeff 3 3 5.0
pair_modify mix arithmetic
""",
}
TAIL = """
neighbor 0.3 bin
neigh_modify every 1 delay 0 check yes
fix 1 all nve
thermo 10
run {steps}
"""


def _text(style, steps):
    return HEAD + STYLES[style] + TAIL.format(steps=steps)


def _thermo_rows(text):
    lines = text.splitlines()
    for k, line in enumerate(lines):
        if line.lstrip().startswith("Step"):
            out = [line]
            for row in lines[k + 1:]:
                if row.startswith("Loop time"):
                    return out
                out.append(row)
    return []


@pytest.mark.parametrize("style", sorted(STYLES))
def test_step0_energy_pressure_forces_match_lammps(tmp_path, style):
    text = _text(style, 0)
    lmp = lammps_run(text)
    pe, press = lmp.get_thermo("pe"), lmp.get_thermo("press")
    f_ref = lammps_by_id(lmp, "f")
    sim = mdgpu.Simulation.from_lammps(write(tmp_path, text), backend="cpu")
    row = sim.thermo_runs[0]
    assert row["E_pair"][0] == pytest.approx(pe, rel=1e-12)
    assert row["Press"][0] == pytest.approx(press, rel=1e-12)
    f = sim.forces
    assert np.abs(f_ref).max() > 1.0  # the forces are not trivially zero
    np.testing.assert_allclose(f, f_ref, rtol=0, atol=1e-12 * np.abs(f_ref).max())


@pytest.mark.parametrize("style", sorted(STYLES))
def test_thermo_rows_match_lammps(tmp_path, style):
    text = _text(style, 100)
    ref_log = str(tmp_path / "log.lammps")
    lammps_run(text, log=ref_log).close()
    ours = tmp_path / "log.mdgpu"
    mdgpu.Simulation.from_lammps(write(tmp_path, text), backend="cpu", log=str(ours)).close()
    ref = _thermo_rows(open(ref_log).read())
    assert len(ref) == 12
    assert _thermo_rows(ours.read_text()) == ref


@pytest.mark.parametrize("style", sorted(STYLES))
def test_reference_backend_agrees(tmp_path, style):
    """The numpy reference driver runs the same evaluator on arrays."""
    text = _text(style, 0)
    path = write(tmp_path, text)
    a = mdgpu.Simulation.from_lammps(path, backend="cpu")
    b = mdgpu.Simulation.from_lammps(path, backend="reference")
    np.testing.assert_allclose(a.forces, b.forces, rtol=0, atol=1e-12 * np.abs(b.forces).max())
    assert a.thermo_runs[0]["E_pair"][0] == pytest.approx(b.thermo_runs[0]["E_pair"][0], rel=1e-12)


def test_pair_modify_before_the_box_matches_lammps(tmp_path):
    """LAMMPS takes pair_style and pair_modify before create_box; the settings wait for the box."""
    text = """
units lj
atom_style atomic
pair_style lj/cut 2.5
pair_modify tail yes mix arithmetic
lattice fcc 0.8442
region box block 0 4 0 4 0 4
create_box 2 box
create_atoms 1 box
mass * 1.0
pair_coeff 1 1 1.0 1.0
pair_coeff 2 2 0.5 1.2
velocity all create 1.44 87287 loop geom
thermo 10
fix 1 all nve
run 20
"""
    ref_log = str(tmp_path / "log.lammps")
    lammps_run(text, log=ref_log).close()
    ours = tmp_path / "log.mdgpu"
    sim = mdgpu.Simulation.from_lammps(write(tmp_path, text), backend="cpu", log=str(ours))
    assert sim.pair.tail and sim.pair.mix == "arithmetic"
    sim.close()
    ref = _thermo_rows(open(ref_log).read())
    assert len(ref) == 4
    assert _thermo_rows(ours.read_text()) == ref


def test_unknown_pair_style_is_refused(tmp_path):
    path = write(tmp_path, "units lj\npair_style born 2.5\n")
    assert script_error(path).endswith("pair_style born is not supported by mdgpu "
                                       "(supported: lj/cut, lj/smooth/linear, soft)")


def test_soft_coeff_usage(tmp_path):
    path = write(tmp_path, HEAD + "pair_style soft 1.0\npair_coeff 1 1\n")
    assert script_error(path).endswith("missing arguments (usage: pair_coeff I J A [RC])")


ROOT = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "mdgpu")


def _sources():
    for dirpath, _, files in os.walk(ROOT):
        for f in files:
            if f.endswith(".py"):
                path = os.path.join(dirpath, f)
                yield os.path.relpath(path, ROOT), open(path).read()


@pytest.mark.parametrize("name", sorted(load("pair")))
def test_a_pair_style_is_named_only_in_its_own_module(name):
    """Adding a pair style touches one engine file: its name as a string literal and its
    class name appear nowhere else under mdgpu/ (known_names.py is a data table of names)."""
    cls = load("pair")[name]
    own = os.path.relpath(cls.__module__.replace(".", os.sep) + ".py", "mdgpu")
    literal = re.compile(r"""["']%s["']""" % re.escape(name))
    word = re.compile(r"\b%s\b" % re.escape(cls.__name__))
    # device_check.py and paths.py, the GPU benchmark, state in.lj's input; fix halt's
    # `error soft` is that fix's keyword, not the pair style
    allowed = {own, os.path.join("lammps", "known_names.py"), os.path.join("backends", "cuda", "device_check.py"),
               os.path.join("backends", "cuda", "paths.py")}
    if name == "soft":
        allowed.add(os.path.join("fix", "halt.py"))
    offenders = [rel for rel, text in _sources()
                 if rel not in allowed and (literal.search(text) or word.search(text))]
    assert offenders == []


def test_backends_name_no_pair_style():
    """The drivers are generic: no style name, LJ coefficient or potentials module in backends/
    (device_check.py and paths.py, the GPU benchmark, state in.lj's input and are not drivers)."""
    pattern = re.compile(r"lj|LJ|potentials|soft|smooth")
    offenders = [(rel, m.group(0)) for rel, text in _sources()
                 if rel.startswith("backends") and not rel.endswith(("device_check.py", os.path.join("cuda", "paths.py")))
                 for m in [pattern.search(text)] if m]
    assert offenders == []
