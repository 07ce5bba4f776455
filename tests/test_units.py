"""Unit styles against LAMMPS (the lammps module, same process): constants, the units command,
thermo and velocities in real/metal, and one physical system in three unit styles."""
import os
import re

import numpy as np
import pytest

from conftest import INPUTS, lammps_by_id, lammps_run, mdgpu_run, script_error, write
from test_lammps_agreement import _thermo_rows
import mdgpu
from mdgpu.units import UNITS

STYLES = ["lj", "real", "metal", "si", "cgs", "electron", "micro", "nano"]

# Argon in the three acceptance inputs (inputs/in.argon_*): sigma, epsilon, kB T scale.
SIGMA = {"lj": 1.0, "real": 3.405, "metal": 3.405}
EPS = {"lj": 1.0, "real": 0.23806736266, "metal": 0.010323576914}
TSCALE = {"lj": 1.0, "real": 119.8, "metal": 119.8}


def _argon(style):
    return os.path.join(INPUTS, f"in.argon_{style}")


@pytest.mark.parametrize("style", STYLES)
def test_constants_and_defaults_match_lammps(tmp_path, style):
    """Every constant of mdgpu.units against LAMMPS's after ``units STYLE``; the default skin
    from LAMMPS's neighbour cutoff (pair cutoff 1 + skin) and the timestep mdgpu sets."""
    log = str(tmp_path / "log.lammps")
    lmp = lammps_run(f"""
        units {style}
        region b block 0 4 0 4 0 4 units box
        create_box 1 b
        create_atoms 1 single 1 1 1 units box
        create_atoms 1 single 2.5 1 1 units box
        mass 1 1.0
        pair_style lj/cut 1.0
        pair_coeff 1 1 0.0 0.1
        run 0
        """, log=log)
    u = UNITS[style]
    for name in ("boltz", "mvv2e", "ftm2v", "nktv2p", "mv2d", "dt", "femtosecond"):
        assert getattr(u, name) == lmp.extract_global(name), name
    lmp.close()
    cutoff = re.search(r"master list distance cutoff = (\S+)", open(log).read()).group(1)
    assert float(cutoff) == pytest.approx(1.0 + u.skin, rel=1e-12)
    sim = mdgpu_run(tmp_path, f"units {style}\n", skip_runs=True)
    assert sim.units is u and sim.dt == u.dt and sim.neighbor.skin == u.skin


def test_units_resets_timestep_and_skin_as_lammps(tmp_path):
    text = "units lj\ntimestep 3.0\nneighbor 0.7 bin\nunits metal\n"
    lmp = lammps_run(text)
    assert lmp.extract_global("dt") == 0.001
    lmp.close()
    sim = mdgpu_run(tmp_path, text, skip_runs=True)
    assert (sim.dt, sim.neighbor.skin) == (0.001, 2.0)


@pytest.mark.parametrize("text,line,reason", [
    ("units foo\n", 1, "unknown units style foo"),
    ("units real metal\n", 1, "Illegal units command: expected 1 argument but found 2"),
    ("units\n", 1, "Illegal units command: expected 1 argument but found 0"),
    ("units metal\nlattice fcc -3.6\n", 2, "lattice fcc scale must be positive, got -3.6"),
    ("region b block 0 1 0 1 0 1 units box\ncreate_box 1 b\nunits real\n", 3,
     "units must come before the simulation box is defined"),
])
def test_units_refusals(tmp_path, text, line, reason):
    path = write(tmp_path, text)
    cmd = text.splitlines()[line - 1].split()[0]
    assert script_error(path) == f"{path}:{line}: {cmd}: {reason}"


@pytest.mark.parametrize("style", ["lj", "real", "metal"])
def test_argon_step0_matches_lammps(tmp_path, style):
    """Step 0 of the argon inputs: positions from the lattice constant and thermo; per-atom
    forces, positions and velocities after 10 steps (at step 0 the perfect lattice has none)."""
    text = open(_argon(style)).read()
    lmp = lammps_run(text.replace("run             100", "run 0"))
    ref = {k: lmp.get_thermo(k) for k in ("pe", "ke", "temp", "press", "enthalpy", "density", "pxx", "pyz")}
    x_ref = lammps_by_id(lmp, "x")
    lmp.close()
    sim = mdgpu.Simulation.from_lammps(_argon(style), backend="cpu", skip_runs=True)
    row = sim.thermo_runs[0]
    np.testing.assert_array_equal(sim.positions, x_ref)
    for key, col in (("pe", "PotEng"), ("ke", "KinEng"), ("temp", "Temp"), ("press", "Press"),
                     ("enthalpy", "Enthalpy"), ("density", "Density"), ("pxx", "Pxx"), ("pyz", "Pyz")):
        assert row[col][0] == pytest.approx(ref[key], rel=1e-10, abs=0), key
    text = text.replace("run             100", "run 10")
    lmp = lammps_run(text)
    ref = {k: lammps_by_id(lmp, k) for k in ("f", "x", "v")}
    lmp.close()
    sim = mdgpu_run(tmp_path, text)
    for k, ours in (("f", sim.forces), ("x", sim.positions), ("v", sim.velocities)):
        np.testing.assert_allclose(ours, ref[k], rtol=1e-10, atol=1e-10 * np.abs(ref[k]).max(), err_msg=k)


@pytest.mark.parametrize("style,modify", [("lj", ""), ("real", ""), ("metal", ""),
                                          ("real", "thermo_modify norm yes"), ("lj", "thermo_modify norm no")])
def test_argon_thermo_rows_match_lammps_character_for_character(tmp_path, style, modify):
    """100 steps of fix nve, printed every 10: LAMMPS's rows exactly (norm: LAMMPS's default
    per unit style, and overridden); the lattice spacing line too."""
    text = open(_argon(style)).read().replace("run             100", f"{modify}\nrun 100")
    lmp_log = str(tmp_path / "log.lammps")
    lammps_run(text, log=lmp_log).close()
    ours = tmp_path / "log.mdgpu"
    mdgpu_run(tmp_path, text, log=str(ours)).close()
    ref, mine = open(lmp_log).read(), ours.read_text()
    ref_rows, our_rows = _thermo_rows(ref), _thermo_rows(mine)
    assert len(ref_rows) == 12
    assert our_rows == ref_rows
    spacing = [[line for line in t.splitlines() if line.startswith("Lattice spacing")] for t in (ref, mine)]
    assert spacing[0] == spacing[1] and len(spacing[0]) == 1


def _reduced(style):
    sim = mdgpu.Simulation.from_lammps(_argon(style), backend="cpu")
    u, n = sim.units, sim.state.natoms
    t = sim.thermo
    per_atom = 1.0 if style == "lj" else 1.0 / n  # lj prints per atom (norm yes), real/metal totals
    eps, sig = EPS[style], SIGMA[style]
    out = {
        "T": t["Temp"] / TSCALE[style],
        "pe": t["PotEng"] * per_atom / eps,
        "ke": t["KinEng"] * per_atom / eps,
        "etotal": t["TotEng"] * per_atom / eps,
        "press": t["Press"] / u.nktv2p * sig ** 3 / eps,
        "time": t["Time"] / (sim.dt / 0.005),
        "density": t["Density"] / u.mv2d / 39.948 * sig ** 3 if style != "lj" else t["Density"],
    }
    return out, sim.positions / sig


def test_three_unit_styles_give_the_same_reduced_trajectory():
    """in.argon_lj, _real and _metal are one system: T*, P*, E*/N, time and the positions
    after 100 steps agree to the precision the decimal conversions carry."""
    ref, x_ref = _reduced("lj")
    for style in ("real", "metal"):
        red, x = _reduced(style)
        for key in ref:
            np.testing.assert_allclose(red[key], ref[key], rtol=1e-12, atol=1e-12 * np.abs(ref[key]).max(),
                                       err_msg=f"{style} {key}")
        np.testing.assert_allclose(x, x_ref, rtol=0, atol=1e-12)


REAL_SETUP = """
units real
lattice fcc 5.26
region box block 0 4 0 3 0 3
create_box 2 box
create_atoms 1 box basis 2 2 basis 4 2
mass 1 39.948
mass 2 83.798
pair_style lj/cut 8.5
pair_coeff * * 0.238 3.405
"""


@pytest.mark.parametrize("units", ["real", "metal"])
@pytest.mark.parametrize("command", [
    "velocity all create 300.0 4928459 loop all dist gaussian",
    "velocity all create 85.0 4928459 loop local mom yes rot yes",
    "velocity all create 120.0 87287 loop geom\nvelocity all scale 200.0",
    "velocity all create 120.0 87287\nvelocity all set 0.01 NULL -0.02",
    "velocity all create 120.0 87287\nvelocity all set 0.01 NULL -0.02 units box",
    "velocity all create 120.0 87287\nvelocity all ramp vx 0.001 0.004 z 0.5 2.5 sum yes",
])
def test_velocities_in_real_and_metal_units_match_lammps(tmp_path, units, command):
    """Temperatures with kB/mvv2e, velocity set/ramp in lattice units (spacing 5.26 Angstrom)."""
    text = REAL_SETUP.replace("units real", f"units {units}") + command + "\n"
    lmp = lammps_run(text)
    v_ref = lammps_by_id(lmp, "v")
    lmp.close()
    sim = mdgpu_run(tmp_path, text)
    np.testing.assert_allclose(sim.velocities, v_ref, rtol=1e-13, atol=1e-13 * np.abs(v_ref).max())


@pytest.mark.parametrize("extra", ["pair_modify tail yes", "pair_modify shift yes"])
def test_tail_and_shift_in_real_units_match_lammps(tmp_path, extra):
    text = REAL_SETUP + f"{extra}\nvelocity all create 150.0 87287\n" \
        "thermo_style custom step temp pe evdwl ke etotal press pxx enthalpy\nrun 0\n"
    lmp = lammps_run(text)
    ref = {k: lmp.get_thermo(k) for k in ("pe", "evdwl", "press", "pxx", "enthalpy", "etotal")}
    lmp.close()
    sim = mdgpu_run(tmp_path, text)
    row = sim.thermo_runs[0]
    for key, col in (("pe", "PotEng"), ("evdwl", "E_vdwl"), ("press", "Press"), ("pxx", "Pxx"),
                     ("enthalpy", "Enthalpy"), ("etotal", "TotEng")):
        assert row[col][0] == pytest.approx(ref[key], rel=1e-10, abs=0), key


def _performance_labels(log_text):
    lines = [line for line in log_text.splitlines() if line.startswith("Performance:")]
    # the numbers and the atom-step prefix (it follows the speed) aside, the words per unit style
    return [re.sub(r"\d+\.\d+", "#", re.sub(r" [kM]atom-step/s", " atom-step/s", line)) for line in lines]


@pytest.mark.parametrize("style", ["lj", "real", "electron", "si", "nano"])
def test_performance_line_per_unit_style_as_lammps(tmp_path, style):
    text = f"""
        units {style}
        region b block 0 4 0 4 0 4 units box
        create_box 1 b
        create_atoms 1 single 1 1 1 units box
        create_atoms 1 single 2.5 1 1 units box
        mass 1 1.0
        pair_style lj/cut 1.0
        pair_coeff 1 1 0.0 0.1
        fix 1 all nve
        run 20
        """
    lmp_log = str(tmp_path / "log.lammps")
    lammps_run(text, log=lmp_log).close()
    ours = tmp_path / "log.mdgpu"
    mdgpu_run(tmp_path, text, log=str(ours)).close()
    ref = _performance_labels(open(lmp_log).read())
    assert _performance_labels(ours.read_text()) == ref
    assert len(ref) == (0 if style == "si" else 1)
    assert "Unit style    : " + style in ours.read_text()


def test_dump_and_write_data_in_real_units_as_lammps(tmp_path):
    """Dumps and data files carry the style's numbers unchanged (Angstrom, Angstrom/fs): a
    custom dump equals LAMMPS's text; write_data names the style and LAMMPS reads it back to
    the thermo of its own file."""
    text = open(_argon("real")).read().replace(
        "run             100",
        "dump 1 all custom 20 {dump} id type x y z vx vy vz\ndump_modify 1 sort id\nrun 40\nwrite_data {data}")
    lmp_dump, our_dump = tmp_path / "lmp.dump", tmp_path / "our.dump"
    lmp_data, our_data = tmp_path / "lmp.data", tmp_path / "our.data"
    lammps_run(text.format(dump=lmp_dump, data=lmp_data)).close()
    mdgpu_run(tmp_path, text.format(dump=our_dump, data=our_data)).close()
    assert our_dump.read_text() == lmp_dump.read_text()
    assert ", units = real" in our_data.read_text().splitlines()[0]
    read = "units real\npair_style lj/cut 8.5125\nread_data {}\npair_coeff 1 1 0.23806736266 3.405\n" \
        "thermo_style custom step temp pe press\nrun 0\n"
    thermo = []
    for path in (lmp_data, our_data):
        lmp = lammps_run(read.format(path))
        thermo.append([lmp.get_thermo(k) for k in ("temp", "pe", "press")])
        lmp.close()
    # the two 40-step trajectories differ in the last bits (force summation order)
    assert thermo[1] == pytest.approx(thermo[0], rel=1e-12, abs=0)


# The argon system of inputs/in.argon_* in the other five styles: sigma, epsilon, mass as
# decimals in the style's units; lattice constant, temperature, cutoff, skin and timestep
# derived from them (repr: the exact doubles).
OTHER = {"si": ("3.405e-10", "1.6540e-21", "6.6335e-26"), "cgs": ("3.405e-8", "1.6540e-14", "6.6335e-23"),
         "electron": ("6.4345", "3.7938e-4", "39.948"), "micro": ("3.405e-4", "1.6540e-9", "6.6335e-14"),
         "nano": ("0.3405", "1.6540e-3", "6.6335e-5")}


def _argon_script(style):
    u = UNITS[style]
    sig, eps, m = OTHER[style]
    s, e, mm = float(sig), float(eps), float(m)
    tau = s * np.sqrt(mm / (e * u.ftm2v))  # x'' = ftm2v F / m
    return open(_argon("lj")).read().replace("units           lj", f"units {style}").replace(
        "fcc 0.8442", f"fcc {s * (4 / 0.8442) ** (1 / 3)!r}").replace(
        "mass            1 1.0", f"mass 1 {m}").replace(
        "create 1.2 87287", f"create {1.2 * e / u.boltz!r} 87287").replace(
        "lj/cut 2.5", f"lj/cut {2.5 * s!r}").replace(
        "pair_coeff      1 1 1.0 1.0", f"pair_coeff 1 1 {eps} {sig}").replace(
        "neighbor        0.3 bin", f"neighbor {0.3 * s!r} bin").replace(
        "timestep        0.005", f"timestep {0.005 * float(tau)!r}")


@pytest.mark.parametrize("style", sorted(OTHER))
def test_argon_in_the_other_styles_matches_lammps_and_lj(tmp_path, style):
    """si, cgs, electron, micro, nano: LAMMPS's 100-step rows character for character, and
    the reduced trajectory of in.argon_lj. electron's mvv2e * ftm2v is 1 only to ~1e-8 in
    LAMMPS's constants, so there the reduced dynamics carry that difference."""
    text = _argon_script(style)
    assert f"units {style}" in text and "lj/cut 2.5\n" not in text
    lmp_log = str(tmp_path / "log.lammps")
    lammps_run(text, log=lmp_log).close()
    ours = tmp_path / "log.mdgpu"
    sim = mdgpu_run(tmp_path, text, log=str(ours))
    sim.close()
    ref_rows = _thermo_rows(open(lmp_log).read())
    assert len(ref_rows) == 12 and _thermo_rows(ours.read_text()) == ref_rows
    u, n = sim.units, sim.state.natoms
    sig, eps, _ = (float(v) for v in OTHER[style])
    t = sim.thermo
    red = {"T": t["Temp"] * u.boltz / eps, "pe": t["PotEng"] / n / eps, "etotal": t["TotEng"] / n / eps,
           "press": t["Press"] / u.nktv2p * sig ** 3 / eps}
    ref, x_ref = _reduced("lj")
    tol = 1e-8 if style == "electron" else 1e-12
    for key in red:
        np.testing.assert_allclose(red[key], ref[key], rtol=tol, atol=tol * np.abs(ref[key]).max(), err_msg=key)
    np.testing.assert_allclose(sim.positions / sig, x_ref, rtol=0, atol=tol)


THERMOSTATS = {
    "nvt": "fix 1 all nvt temp {T} {T2} {damp}",
    "langevin": "fix 1 all nve\nfix 2 all langevin {T} {T2} {damp} 48279 zero yes",
    "temp/rescale+momentum": "fix 1 all nve\nfix 2 all temp/rescale 5 {T} {T2} {window} 0.5\n"
                             "fix 3 all momentum 10 linear 1 1 1 angular",
}


@pytest.mark.parametrize("style", ["real", "metal"])
@pytest.mark.parametrize("fix", sorted(THERMOSTATS))
def test_thermostats_in_real_and_metal_units_match_lammps_rows(tmp_path, style, fix):
    """The fixes carry the unit constants (kB in the NVT targets and chain masses, langevin's
    gfactors with ftm2v and mvv2e, temp/rescale's energy): LAMMPS's printed rows exactly,
    ecouple and econserve included, over 100 steps of a ramped target."""
    kelvin = 119.8  # argon epsilon / kB
    # damping of 0.1 tau in each style's time unit (tau = 2156.348 fs = 2.156348 ps)
    damp = {"real": 215.6348090340063, "metal": 0.2156348090340063}[style]
    text = open(_argon(style)).read()
    text = text.replace("fix             1 all nve\n", THERMOSTATS[fix].format(
        T=1.2 * kelvin, T2=1.5 * kelvin, damp=damp, window=0.02 * kelvin) + "\n")
    text = text.replace("thermo_style    custom step time temp pe ke etotal enthalpy press pxx pyz vol density",
                        "thermo_style    custom step temp pe etotal press ecouple econserve")
    lmp_log = str(tmp_path / "log.lammps")
    lammps_run(text, log=lmp_log).close()
    ours = tmp_path / "log.mdgpu"
    mdgpu_run(tmp_path, text, log=str(ours)).close()
    ref_rows, our_rows = _thermo_rows(open(lmp_log).read()), _thermo_rows(ours.read_text())
    assert len(ref_rows) == 12
    assert our_rows == ref_rows
