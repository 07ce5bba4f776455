"""The lammps module's calls on Simulation (command, commands_string/list, file, get_thermo,
extract_*), from_string, the Python builder, run callbacks, keep() across timestep changes and
the thermo table's column order (issue 15)."""
from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

import mdgpu
from mdgpu import MdgpuError, Simulation

SETUP = mdgpu.lj_fluid_script(cells=3, thermo=10)


def _rows(sim):
    return {k: np.asarray(v) for k, v in sim.thermo.items()}


def test_commands_one_by_one_equal_the_script(tmp_path):
    path = tmp_path / "in.api"
    path.write_text(SETUP + "run 30\nvelocity all scale 1.2\nrun 20\n")
    script = Simulation.from_lammps(str(path), backend="cpu")
    sim = Simulation.from_string(SETUP, backend="cpu")
    sim.command("run 30")
    sim.commands_list(["velocity all scale 1.2", "run 20"])
    a, b = _rows(script), _rows(sim)
    assert list(a) == list(b)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])
    np.testing.assert_array_equal(script.positions, sim.positions)


def test_builder_gives_the_state_of_the_equivalent_script(tmp_path):
    # Written by hand, as a LAMMPS user would: the builder must mean exactly this.
    text = """units lj
atom_style atomic
lattice fcc 0.8
region box block 0 3 0 3 0 3
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.2 4711 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
neighbor 0.3 bin
neigh_modify delay 0 every 20 check no
timestep 0.004
fix 1 all nvt temp 1.2 1.2 0.5
thermo 10
run 40
"""
    path = tmp_path / "in.hand"
    path.write_text(text)
    script = Simulation.from_lammps(str(path), backend="cpu")
    built = mdgpu.lj_fluid(backend="cpu", cells=3, density=0.8, temperature=1.2, seed=4711, dt=0.004,
                           thermo=10, ensemble="nvt")
    built.command("run 40")
    a, b = _rows(script), _rows(built)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])


def test_commands_string_with_continuation_and_file(tmp_path):
    sim = Simulation.from_string(SETUP, backend="cpu")
    sim.commands_string("thermo_style custom step temp &\n  pe\nrun 10")
    assert list(sim.thermo) == ["Step", "Temp", "PotEng"]
    extra = tmp_path / "in.more"
    extra.write_text("run 10\n")
    sim.file(str(extra))
    assert sim.step == 20
    assert sim.thermo["Step"].tolist() == [0, 10, 20]


def test_get_thermo_is_the_printed_value():
    sim = Simulation.from_string(SETUP + "thermo_style custom step temp pe press\nrun 20\n", backend="cpu")
    for key, header in (("temp", "Temp"), ("pe", "PotEng"), ("press", "Press")):
        assert sim.get_thermo(key) == pytest.approx(sim.thermo[header][-1], rel=1e-12)
    assert sim.get_thermo("step") == 20
    with pytest.raises(MdgpuError, match="get_thermo: unknown thermo keyword tmp"):
        sim.get_thermo("tmp")


def test_command_errors_are_one_line_and_clear_is_refused():
    sim = Simulation.from_string(SETUP, backend="cpu")
    with pytest.raises(MdgpuError) as exc:
        sim.command("fix 2 all nvt temp 1.0")
    assert "\n" not in str(exc.value) and str(exc.value).startswith("<command>:1: fix:")
    with pytest.raises(MdgpuError, match="clear cannot replace a Simulation driven from Python"):
        sim.command("clear")
    with pytest.raises(MdgpuError, match="command takes one line"):
        sim.command("run 1\nrun 2")
    with pytest.raises(MdgpuError, match="commands_list takes a list of strings"):
        sim.commands_list("run 1")


def test_extract_global_and_writable_extract_atom():
    sim = Simulation.from_string(SETUP, backend="cpu")
    assert sim.extract_global("natoms") == 108 == sim.natoms
    assert sim.extract_global("ntypes") == 1 and sim.extract_global("units") == "lj"
    assert sim.extract_global("dt") == 0.005
    lo, hi = sim.extract_global("boxlo"), sim.extract_global("boxhi")
    np.testing.assert_allclose(np.subtract(hi, lo), 3 * (4 / 0.8442) ** (1 / 3), rtol=1e-14)
    v = sim.extract_atom("v")
    v[:] = 0.0  # written into the state: the next run starts from rest
    sim.command("run 0")
    assert sim.get_thermo("temp") == 0.0
    with pytest.raises(MdgpuError, match="extract_atom: unknown name q"):
        sim.extract_atom("q")


def test_callback_sees_the_state_of_its_step():
    sim = mdgpu.lj_fluid(backend="cpu", cells=3, thermo=0)
    seen = {}
    sim.run(30, every=10, callback=lambda s: seen.setdefault(s.step, s.positions.copy()))
    assert sorted(seen) == [0, 10, 20, 30]
    np.testing.assert_array_equal(seen[30], sim.positions)
    ref = mdgpu.lj_fluid(backend="cpu", cells=3, thermo=0)
    ref.run(20)
    np.testing.assert_array_equal(seen[20], ref.positions)
    with pytest.raises(MdgpuError, match="every must be a positive number of steps"):
        sim.run(10, every=0, callback=print)
    with pytest.raises(MdgpuError, match="every is the interval of a callback"):
        sim.run(10, every=5)


@pytest.mark.parametrize("bad", [1.5, "10", None, True])
def test_run_refuses_a_step_count_that_is_not_an_integer(bad):
    sim = mdgpu.lj_fluid(backend="cpu", cells=2, thermo=0)
    with pytest.raises(MdgpuError, match="number of steps must be an integer"):
        sim.run(bad)


def test_keep_follows_a_timestep_change():
    sim = mdgpu.lj_fluid(backend="cpu", cells=2, thermo=0)
    sim.keep(every=5)
    sim.dt = 0.002
    sim.run(20)
    u = sim.universe()
    assert u.trajectory.dt == pytest.approx(5 * 0.002, rel=1e-6)
    np.testing.assert_allclose(sim.recorder.times, [0.0, 0.01, 0.02, 0.03, 0.04], rtol=1e-12)
    sim.dt = 0.004  # frames after this are 0.02 apart: the universe refuses to misstate them
    sim.run(10)
    assert sim.time == pytest.approx(0.04 + 10 * 0.004, rel=1e-12)
    assert sim.get_thermo("time") == pytest.approx(sim.time, rel=1e-12)
    with pytest.raises(ValueError, match="not evenly spaced in time"):
        sim.universe()


def test_two_runs_give_one_row_per_step():
    sim = Simulation.from_string(SETUP + "run 20\nrun 20\n", backend="cpu")
    assert sim.thermo["Step"].tolist() == [0, 10, 20, 30, 40]
    assert sim.thermo["Step"].dtype.kind == "i"


def test_thermo_column_order_is_the_same_in_every_process(tmp_path):
    code = ("import mdgpu; s = mdgpu.Simulation.from_string(mdgpu.lj_fluid_script(cells=2) + "
            "'thermo_style custom step pe ke etotal temp press vol\\nrun 0\\nthermo_style custom step "
            "density lx temp\\nrun 0\\n', backend='reference'); print(','.join(s.thermo))")
    orders = set()
    for seed in ("1", "2", "3"):
        env = dict(os.environ, PYTHONHASHSEED=seed)
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
        orders.add(out.stdout.strip())
    assert orders == {"Step,PotEng,KinEng,TotEng,Temp,Press,Volume,Density,Lx"}
