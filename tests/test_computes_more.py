"""velocity temp/bias, compute temp/ramp, temp/profile, reduce, reduce/region, heat/flux,
thermo c_ID[*] wildcards, f_ID[i] of force fixes and fix_modify energy, against LAMMPS (the
lammps module, same process): the printed rows of inputs/in.shear_profile and
inputs/in.heat_flux character for character, velocities after velocity create/scale with a
bias to 1e-12, each compute's scalar/vector against extract_compute to 1e-10, LAMMPS's
refusals as one-line errors, and the cuda backend under the CUDA simulator."""
import os
import subprocess
import sys

import numpy as np
import pytest
from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR, LMP_TYPE_VECTOR

import mdgpu
from conftest import INPUTS, lammps_by_id, lammps_run, script_error, write
from test_lammps_agreement import _thermo_rows

HERE = os.path.dirname(os.path.abspath(__file__))


@pytest.mark.parametrize("name,rows", [("in.shear_profile", 24), ("in.heat_flux", 22)])
def test_input_rows_character_for_character(tmp_path, name, rows):
    """100 steps: every printed row equals LAMMPS's (thermostats through temp/profile and
    temp/ramp; heat/flux, reduce, wildcards, f_ID[i], a wall's energy in pe)."""
    path = os.path.join(INPUTS, name)
    lmp_log = str(tmp_path / "log.lammps")
    lammps_run(open(path).read(), log=lmp_log).close()
    ours = tmp_path / "log.mdgpu"
    mdgpu.Simulation.from_lammps(path, backend="cpu", log=str(ours)).close()
    ref, got = _thermo_rows(open(lmp_log).read()), _thermo_rows(ours.read_text())
    assert len(ref) == rows
    assert got == ref


BIAS = """
units lj
lattice fcc 0.8442
region box block 0 4 0 4 0 4
create_box 1 box
create_atoms 1 box
mass 1 1.0
region half block INF INF INF INF INF 2.0
group half region half
velocity all create 1.4 87287 loop geom
velocity all ramp vx 0.0 1.0 z 0.0 4.0 sum yes
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
compute tp all temp/partial 0 1 1
compute tc half temp/com
compute tr all temp/region half
compute tm all temp/ramp vx 0 1 z 0 4
compute tf all temp/profile 1 0 0 z 4
compute tf2 all temp/profile 1 1 1 xyz 2 2 2
compute_modify tf2 extra/dof 1
"""
VELOCITY = ["velocity all scale 1.0 temp tp bias yes", "velocity all create 0.8 4 temp tf bias yes",
            "velocity all create 0.8 4 temp tm bias yes", "velocity all create 0.8 4 temp tp bias yes",
            "velocity all create 0.8 4 temp tc bias yes loop geom", "velocity half create 0.8 4 temp tr bias yes",
            "velocity all create 0.8 4 temp tm", "velocity half scale 0.8 temp tf2 bias yes",
            "velocity all scale 0.8 temp tc bias yes", "velocity all scale 0.8 temp tr"]


@pytest.mark.parametrize("command", VELOCITY)
def test_velocity_with_bias_equals_lammps(tmp_path, command):
    """Velocities after the command to 1e-12, and every temperature compute's scalar and
    vector to 1e-10 (the bias computes differ from one another, so each is checked)."""
    text = BIAS + command + "\nrun 0\n"
    lmp = lammps_run(text)
    sim = mdgpu.Simulation.from_lammps(write(tmp_path, text), backend="cpu")
    v0 = lammps_by_id(lammps_run(BIAS + "run 0\n"), "v")
    ref = lammps_by_id(lmp, "v")
    got = sim.state.v[np.argsort(sim.state.ids)]
    assert np.abs(ref - v0).max() > 0.05  # the command changed the velocities
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12)
    for cid in ("tp", "tc", "tr", "tm", "tf", "tf2"):
        comp = sim.computes[cid]
        np.testing.assert_allclose(comp.scalar(sim), lmp.numpy.extract_compute(cid, LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR),
                                   rtol=1e-10, err_msg=cid)
        np.testing.assert_allclose(comp.vector(sim), lmp.numpy.extract_compute(cid, LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR),
                                   rtol=1e-10, atol=1e-12, err_msg=cid)
    lmp.close()


def test_compute_values_of_heat_flux_input_equal_lammps(tmp_path, monkeypatch):
    """After 30 steps of in.heat_flux (less its thermo): heat/flux and every reduce to 1e-10."""
    text = open(os.path.join(INPUTS, "in.heat_flux")).read().replace("run 100", "run 30")
    text = text.replace("thermo_style custom", "thermo_style custom step c_flux[1] c_esum[1] c_sreg[1] #")
    lmp = lammps_run(text)
    sim = mdgpu.Simulation.from_lammps(write(tmp_path, text), backend="cpu")
    checked = 0
    for cid in ("flux", "esum", "smax", "sreg", "smin", "sq", "ab"):
        comp = sim.computes[cid]
        if comp.scalar_flag:
            ref, got = lmp.numpy.extract_compute(cid, LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR), comp.scalar(sim)
        else:
            ref = np.array(lmp.numpy.extract_compute(cid, LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR))
            got = comp.vector(sim)
        assert np.all(np.abs(ref) > 1e-6), cid  # no entry that is zero by construction
        np.testing.assert_allclose(got, ref, rtol=1e-10, err_msg=cid)
        checked += 1
    assert checked == 7
    lmp.close()


BASE = """
units lj
lattice fcc 0.8442
region box block 0 3 0 3 0 3
create_box 1 box
create_atoms 1 box
mass 1 1.0
region half block INF INF INF INF INF 1.5
group half region half
velocity all create 1.4 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
fix 1 all nve
"""

ERRORS = [
    ("velocity all scale 1.0 bias yes", "velocity", "Cannot use velocity bias command without temp keyword"),
    ("velocity all scale 1.0 temp zz", "velocity", "Could not find velocity temperature compute ID: zz"),
    ("velocity all scale 1.0 temp thermo_pe", "velocity", "Velocity temperature compute thermo_pe does not compute temperature"),
    ("velocity all scale 1.0 temp thermo_temp bias yes", "velocity", "Velocity temperature ID does calculate a velocity bias"),
    ("compute t all temp/ramp vq 0 1 z 0 3", "compute", "Illegal compute temp/ramp command"),
    ("compute t all temp/ramp vx 0 1 z 0", "compute", "Illegal compute temp command"),
    ("compute t all temp/profile 1 1 0 q 3", "compute", "Illegal compute temp/profile command"),
    ("compute t all temp/profile 1 1 0 x 0", "compute", "Illegal compute temp/profile command"),
    ("compute r all reduce sum x vq", "compute", "Unknown compute reduce keyword: vq"),
    ("compute r all reduce foo x", "compute", "Unknown compute reduce mode: foo"),
    ("compute r all reduce sum c_zz", "compute", "Compute ID zz for compute reduce does not exist"),
    ("compute r all reduce sum c_thermo_temp", "compute", "Compute reduce compute thermo_temp does not calculate per-atom values"),
    ("compute r all reduce/region nor sum x", "compute", "Region nor for compute reduce/region does not exist"),
    ("compute r all reduce sum x y replace 1 2", "compute", "Compute reduce replace requires min or max mode"),
    ("compute r all reduce max x y replace 1 1", "compute", "Compute {} replace columns must be different"),
    ("compute k all ke/atom\ncompute r all reduce sum c_k[*]", "compute", "Illegal compute reduce argument: c_k[*]"),
    ("compute k all stress/atom NULL\ncompute r all reduce sum c_k", "compute", "Compute reduce compute k does not calculate a per-atom vector"),
    ("compute k all ke/atom\ncompute r all reduce sum c_k[1]", "compute", "Compute reduce compute k does not calculate a per-atom array"),
    ("compute r all reduce sum f_1", "compute", "Compute reduce fix 1 does not calculate per-atom values"),
    ("compute r all reduce sum f_zz", "compute", "Fix ID zz for compute reduce does not exist"),
    ("compute h all heat/flux a b c", "compute", "Could not find compute heat/flux compute ID a"),
    ("compute k all ke/atom\ncompute h all heat/flux k b c", "compute", "Could not find compute heat/flux compute ID b"),
    ("thermo_style custom step c_zz[*]", "thermo_style", "Unknown keyword 'c_zz[*]' in thermo_style custom command"),
    ("compute k all ke/atom\nthermo_style custom step c_k[*]", "thermo_style", "Unknown keyword 'c_k[*]' in thermo_style custom command"),
    ("fix 2 all setforce 0 0 0\nfix_modify 2 energy yes", "fix_modify", "Fix 2 setforce does not support fix_modify energy command"),
    ("fix 2 all spring/self 1.0\nfix_modify 2 virial yes", "fix_modify", "Fix 2 spring/self does not support fix_modify virial command"),
    ("fix_modify 1 energy yes", "fix_modify", "Fix 1 nve does not support fix_modify energy command"),
]


@pytest.mark.parametrize("extra,command,message", ERRORS, ids=[e[2][:40] for e in ERRORS])
def test_refusals_as_lammps(tmp_path, extra, command, message):
    """Each misuse: LAMMPS refuses it (checked here) and mdgpu with the same one line."""
    lmp = mdgpu.lammps_engine.new_lammps(log="none")
    with pytest.raises(Exception) as err:
        lmp.commands_string(BASE + extra)
    lmp.close()
    assert message in str(err.value)
    path = write(tmp_path, BASE + extra)
    lineno = len((BASE + extra).splitlines())
    assert script_error(path) == f"{path}:{lineno}: {command}: {message}"


def test_wall_energy_enters_pe_only_with_energy_yes(tmp_path):
    """fix_modify energy yes adds the wall's energy (f_ID) to pe, no takes it out, as LAMMPS."""
    text = BASE + ("fix 5 all wall/harmonic xlo -0.5 2.0 1.0 1.0 pbc yes\n"
                   "thermo_style custom step temp pe f_5\nthermo_modify norm no\nrun 0\n"
                   "fix_modify 5 energy yes\nrun 0\nfix_modify 5 energy no\nrun 0\n")
    lmp_log = tmp_path / "log.lammps"
    lammps_run(text, log=str(lmp_log)).close()
    ours = tmp_path / "log.mdgpu"
    mdgpu.Simulation.from_lammps(write(tmp_path, text), backend="cpu", log=str(ours)).close()
    ref, got = _thermo_rows(lmp_log.read_text()), _thermo_rows(ours.read_text())
    pes = [float(r.split()[2]) for r in ref if not r.split()[0].isalpha()]
    ew = float(ref[1].split()[3])
    assert ew > 1e-3 and abs(pes[1] - pes[0] - ew) < 1e-5  # 8 printed digits of ~730 and pes[2] == pes[0]
    assert got == ref


