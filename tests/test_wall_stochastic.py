"""fix wall/reflect/stochastic (diffusive, maxwell, ccl) against LAMMPS: the printed rows and
every atom's position and velocity, with the random stream drawn in LAMMPS's storage order;
LAMMPS's refusals as one-line errors."""
import numpy as np
import pytest
from conftest import lammps_by_id, lammps_run, mdgpu_run, script_error, write
from test_lammps_agreement import _thermo_rows

# A hot fcc gas (256 atoms) between walls in y and z (x periodic): in 100 steps many atoms hit
# every wall, some several times. Walls at the box faces (EDGE) and inside the box.
GAS = """
units lj
boundary p f f
lattice fcc 0.3
region box block 0 4 0 4 0 4
create_box 1 box
create_atoms 1 box
mass * 1.5
velocity all create 3.0 87287 loop geom
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0 2.5
neighbor 0.3 bin
fix 1 all nve
fix 2 all {wall}
thermo_style custom step temp pe etotal press pxx pyy pzz atoms
thermo 10
run 100
"""

CASES = {
    "diffusive": "diffusive 2308 ylo EDGE 1.0 0 0 0 yhi EDGE 2.0 0.5 0 0 zlo EDGE 1.5 0.2 0.1 0 "
                 "zhi 3.8 1.0 0 0 0",
    "maxwell": "maxwell 77 ylo EDGE 1.0 0 0 0 0.6 yhi EDGE 2.0 0.5 0 0 0.3 zlo EDGE 1.5 0.2 0.1 0 1.0 "
               "zhi 3.8 1.0 0 0 0 0.0",
    "ccl": "ccl 345533 ylo EDGE 1.0 0 0 0 0.1 0.2 0.3 yhi EDGE 2.0 0.5 0 0.1 0.9 1.0 0.0 "
           "zlo EDGE 1.5 0.2 0.1 0 0.5 0.5 0.5 zhi 3.8 1.0 0 0 0 0.0 0.4 0.7",
    "units-box": "diffusive 99 zhi 9.0 1.0 0 0 0 zlo 0.0 0.8 0 0 0 ylo EDGE 1.2 0 0 0 yhi 9.2 1.2 0 0 0 "
                 "units box",
}
SPECULAR = "reflect ylo EDGE yhi EDGE zlo EDGE zhi 3.8"


def _text(case):
    return GAS.format(wall="wall/reflect/stochastic " + CASES[case])


def _rows_both(tmp_path, text):
    log = str(tmp_path / "log.lammps")
    lmp = lammps_run(text, log=log)
    ours = tmp_path / "log.mdgpu"
    sim = mdgpu_run(tmp_path, text, log=str(ours))
    return lmp, sim, _thermo_rows(open(log).read()), _thermo_rows(ours.read_text())


@pytest.mark.parametrize("case", list(CASES))
def test_rows_and_atoms_equal_lammps(tmp_path, case):
    """Same rows, same atoms: the walls draw the same numbers for the same atoms."""
    lmp, sim, ref, ours = _rows_both(tmp_path, _text(case))
    assert len(ref) == 12
    assert ours == ref
    np.testing.assert_allclose(sim.positions, lammps_by_id(lmp, "x"), rtol=0, atol=1e-8)
    np.testing.assert_allclose(sim.velocities, lammps_by_id(lmp, "v"), rtol=0, atol=1e-8)


def test_walls_are_hit():
    """Not vacuous: specular walls at the same places give other rows, so atoms hit the
    stochastic walls in these 100 steps."""
    specular = lammps_run(GAS.format(wall="wall/" + SPECULAR)).get_thermo("temp")
    for case in ("diffusive", "maxwell", "ccl"):
        assert abs(lammps_run(_text(case)).get_thermo("temp") - specular) > 1e-3, case


def test_reference_equals_cpu(tmp_path):
    text = _text("ccl").replace("run 100", "run 20").replace("thermo 10", "thermo 5")
    runs = [mdgpu_run(tmp_path, text, backend=b) for b in ("reference", "cpu")]
    for key in ("Temp", "TotEng", "Press", "Pyy"):
        np.testing.assert_allclose(runs[0].thermo[key], runs[1].thermo[key], rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(runs[0].positions, runs[1].positions, rtol=0, atol=1e-10)


def test_stream_continues_across_runs(tmp_path):
    """The generator (and its saved gaussian) persists from one run to the next, as LAMMPS's,
    and the second run's set-up sorts the atoms again (LAMMPS's storage order changes, the
    stream order follows)."""
    text = _text("diffusive").replace("run 100", "run 40\nrun 40\nrun 40")
    lmp, sim, ref, ours = _rows_both(tmp_path, text)
    assert ours == ref
    np.testing.assert_allclose(sim.velocities, lammps_by_id(lmp, "v"), rtol=0, atol=1e-8)


FIX = "fix 2 all wall/reflect/stochastic "
ILLEGAL = "Illegal fix wall/reflect/stochastic command"
REFUSALS = [
    ("diffusive 12 xlo EDGE 1.0 0 0 0", "Cannot use fix wall/reflect/stochastic in periodic dimension"),
    ("diffusive 0 ylo EDGE 1.0 0 0 0", "Random seed must be a positive number"),
    ("diffusive 900000001 ylo EDGE 1.0 0 0 0", "Invalid seed for Marsaglia random # generator"),
    ("foo 12 ylo EDGE 1.0 0 0 0", ILLEGAL),
    ("diffusive 12 ylo EDGE 1.0 0 0.1 0", "The wall velocity must be tangential"),
    ("diffusive 12 ylo EDGE 1.0 0 0 0 ylo EDGE 1.0 0 0 0", "Fix wall/reflect/stochastic command wall defined twice"),
    ("diffusive 12 ylo EDGE 1.0 0 0", ILLEGAL),
    ("maxwell 12 ylo EDGE 1.0 0 0 0", ILLEGAL),
    ("diffusive 12 ylo v_a 1.0 0 0 0",
     "Expected floating point parameter instead of 'v_a' in input script or data file"),
    ("diffusive 12", ILLEGAL),
    ("diffusive 12 ylo EDGE 1.0 0 0 0 units foo", ILLEGAL),
    ("diffusive 12 ylo EDGE 1.0 0 0 0 bar", ILLEGAL),
]


@pytest.mark.parametrize("args,message", REFUSALS, ids=[m[:30] + str(k) for k, (_, m) in enumerate(REFUSALS)])
def test_refusals_as_lammps(tmp_cwd, args, message):
    text = GAS.format(wall="wall/" + SPECULAR).replace("fix 2 all wall/" + SPECULAR, FIX + args)
    with pytest.raises(Exception) as lmp_err:
        lammps_run(text.replace("run 100", "run 0"))
    assert message in str(lmp_err.value)
    path = write(tmp_cwd, text)
    lineno = text.splitlines().index(FIX + args) + 1
    assert script_error(path) == f"{path}:{lineno}: fix: {message}"


def test_zero_wall_temperature_stops_the_run_as_lammps(tmp_cwd):
    """T = 0 gives the Rayleigh draw no width: LAMMPS stops at the first hit, so does mdgpu."""
    text = _text("diffusive").replace("ylo EDGE 1.0", "ylo EDGE 0.0")
    with pytest.raises(Exception) as lmp_err:
        lammps_run(text)
    assert "Invalid Rayleigh parameter" in str(lmp_err.value)
    assert script_error(write(tmp_cwd, text)).endswith("run: Invalid Rayleigh parameter")
