"""fix thermal/conductivity, viscosity, heat and ehex (LAMMPS's non-equilibrium transport
methods) against LAMMPS (the lammps module, same process): the printed thermo rows, f_ID
included, of small LJ liquids with swaps every 10-20 steps or heat added to/removed from two
slabs; LAMMPS's refusals as one-line errors; and the cuda backend under the CUDA simulator
against cpu (cuda_sim_kappa.py, run by test_cuda_simulator.py)."""
import numpy as np
import pytest

from conftest import lammps_run, mdgpu_run, script_error, write
from test_lammps_agreement import _thermo_rows

# 432-atom fcc liquid, 12 lattice spacings along z (the swap direction).
LIQUID = """
units lj
lattice fcc 0.8442
region box block 0 3 0 3 0 12
create_box 1 box
create_atoms 1 box
mass 1 1.0
region hot block INF INF INF INF 0 1
region cold block INF INF INF INF 6 7
velocity all create 1.4 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve
{fixes}
thermo_style custom step temp pe etotal press {extra}
thermo_modify norm no
thermo 20
run 100
"""

# 2-D sheet of 200 atoms (LAMMPS's VISCOSITY/in.mp.2d in small): momentum swaps along y.
SHEET = """
units lj
dimension 2
lattice sq2 0.6
region box block 0 10 0 10 -0.1 0.1
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.0 97287 loop geom
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0
neigh_modify delay 0 every 1
fix 1 all nve
fix 3 all enforce2d
{fixes}
thermo_style custom step temp epair etotal press {extra}
thermo 20
run 200
"""


def _rows_both(tmp_path, text):
    lmp_log = str(tmp_path / "log.lammps")
    lammps_run(text, log=lmp_log).close()
    ours = tmp_path / "log.mdgpu"
    mdgpu_run(tmp_path, text, log=str(ours)).close()
    return _thermo_rows(open(lmp_log).read()), _thermo_rows(ours.read_text())


CASES = {
    "kappa": ("fix 2 all thermal/conductivity 10 z 12", "f_2"),
    "kappa-swap3": ("fix 2 all thermal/conductivity 20 z 12 swap 3", "f_2"),
    "kappa-x": ("fix 2 all thermal/conductivity 10 x 6", "f_2"),
    "viscosity": ("fix 2 all viscosity 10 x z 12", "f_2"),
    "viscosity-vtarget": ("fix 2 all viscosity 10 y z 12 swap 2 vtarget 0.5", "f_2"),
}


@pytest.mark.parametrize("fixes, extra", list(CASES.values()), ids=list(CASES))
def test_liquid_rows_equal_lammps(tmp_path, fixes, extra):
    ref, ours = _rows_both(tmp_path, LIQUID.format(fixes=fixes, extra=extra))
    assert len(ref) == 7
    assert ours == ref
    assert float(ref[-1].split()[-1]) != 0.0  # something was exchanged


def test_sheet_viscosity_rows_equal_lammps(tmp_path):
    ref, ours = _rows_both(tmp_path, SHEET.format(fixes="fix 4 all viscosity 20 x y 10", extra="f_4"))
    assert len(ref) == 12
    assert ours == ref


HEAT_CASES = {
    "heat-regions": ("fix 2 all heat 1 5.0 region hot\nfix 3 all heat 1 -5.0 region cold", "f_2 f_3"),
    "heat-every": ("fix 2 all heat 5 5.0 region hot\nfix 3 all heat 5 -5.0 region cold", "f_2 f_3"),
    "heat-group": ("fix 2 all heat 2 20.0", "f_2"),
    "ehex": ("fix 2 all ehex 1 5.0 region hot\nfix 3 all ehex 1 -5.0 region cold", "f_2 f_3"),
    "ehex-hex": ("fix 2 all ehex 2 5.0 region hot hex\nfix 3 all ehex 2 -5.0 region cold hex", "f_2 f_3"),
    "ehex-group": ("fix 2 all ehex 1 -10.0", "f_2"),
}


@pytest.mark.parametrize("fixes, extra", list(HEAT_CASES.values()), ids=list(HEAT_CASES))
def test_heat_rows_equal_lammps(tmp_path, fixes, extra):
    ref, ours = _rows_both(tmp_path, LIQUID.format(fixes=fixes, extra=extra))
    assert len(ref) == 7
    assert ours == ref
    assert float(ref[-1].split()[-1]) != 1.0  # the velocities were scaled


def test_ehex_correction_moves_positions_as_lammps(tmp_path):
    """eHEX's third-order position correction: positions equal LAMMPS's with and without
    ``hex``, and the two modes differ (the correction is applied)."""
    from conftest import lammps_by_id
    pos = {}
    for mode in ("", " hex"):
        text = LIQUID.format(fixes=f"fix 2 all ehex 1 50.0 region hot{mode}", extra="f_2").replace("run 100", "run 30")
        ref = lammps_by_id(lammps_run(text), "x")
        sim = mdgpu_run(tmp_path, text)
        np.testing.assert_allclose(sim.positions, ref, rtol=0, atol=1e-9)
        pos[mode] = sim.positions
    assert np.abs(pos[""] - pos[" hex"]).max() > 1e-8


REFUSALS = [
    ("fix 2 all thermal/conductivity 10 z", "Illegal fix thermal/conductivity command"),
    ("fix 2 all thermal/conductivity 0 z 20", "Illegal fix thermal/conductivity command"),
    ("fix 2 all thermal/conductivity 10 w 20", "Illegal fix thermal/conductivity command"),
    ("fix 2 all thermal/conductivity 10 z 21", "Illegal fix thermal/conductivity command"),
    ("fix 2 all thermal/conductivity 10 z 2", "Illegal fix thermal/conductivity command"),
    ("fix 2 all thermal/conductivity 10 z 20 swap 0", "Fix thermal/conductivity swap value must be positive"),
    ("fix 2 all thermal/conductivity 10 z 20 swap", "Illegal fix thermal/conductivity command"),
    ("fix 2 all thermal/conductivity 10 z 20 foo 1", "Illegal fix thermal/conductivity command"),
    ("fix 2 all thermal/conductivity 1.5 z 20",
     "Expected integer parameter instead of '1.5' in input script or data file"),
    ("fix 2 all viscosity 10 x z", "Illegal fix viscosity command"),
    ("fix 2 all viscosity 0 x z 20", "Illegal fix viscosity command"),
    ("fix 2 all viscosity 10 w z 20", "Illegal fix viscosity command"),
    ("fix 2 all viscosity 10 x w 20", "Illegal fix viscosity command"),
    ("fix 2 all viscosity 10 x z 21", "Illegal fix viscosity command"),
    ("fix 2 all viscosity 10 x z 2", "Illegal fix viscosity command"),
    ("fix 2 all viscosity 10 x z 20 swap 0", "Fix viscosity swap value must be positive"),
    ("fix 2 all viscosity 10 x z 20 vtarget 0", "Fix viscosity vtarget value must be positive"),
    ("fix 2 all viscosity 10 x z 20 vtarget -1", "Fix viscosity vtarget value must be positive"),
    ("fix 2 all viscosity 10 x z 20 vtarget", "Illegal fix viscosity command"),
    ("fix 2 all viscosity 10 x z 20 bar 2", "Illegal fix viscosity command"),
    ("fix 2 all heat 0 1.0", "Illegal fix heat command"),
    ("fix 2 all heat 1 1.0 region nope", "Region nope for fix heat does not exist"),
    ("fix 2 all heat 1 1.0 region", "Illegal fix heat command"),
    ("fix 2 all heat 1 1.0 foo", "Illegal fix heat command"),
    ("fix 2 all heat 1 abc", "Expected floating point parameter instead of 'abc' in input script or data file"),
    ("fix 2 all heat 1 v_q", "fix heat with a variable eflux (v_q) is not supported by mdgpu"),
    ("fix 2 all ehex 0 1.0", "Illegal fix ehex command"),
    ("fix 2 all ehex 1 1.0 region nope", "Region nope for fix ehex does not exist"),
    ("fix 2 all ehex 1 1.0 region", "Illegal fix ehex command: wrong number of parameters "),
    ("fix 2 all ehex 1 1.0 foo", "Illegal fix ehex keyword "),
    ("fix 2 all ehex 1 1.0 com", "You can only use the keyword 'com' together with the keyword 'constrain' "),
    ("fix 2 all ehex 1 v_q", "Expected floating point parameter instead of 'v_q' in input script or data file"),
]


def _lammps_error(text):
    try:
        lammps_run(text).close()
    except Exception as err:  # the lammps module raises with LAMMPS's ERROR line
        return str(err).splitlines()[0]
    return None


@pytest.mark.parametrize("line, message", REFUSALS, ids=[line for line, _ in REFUSALS])
def test_refusals_are_one_line(tmp_cwd, line, message):
    text = LIQUID.format(fixes=line, extra="").replace("run 100", "")
    path = write(tmp_cwd, text)
    lineno = text.splitlines().index(line) + 1
    assert script_error(path) == f"{path}:{lineno}: fix: {message}"
    if "mdgpu" not in message:  # LAMMPS's own words
        assert _lammps_error(text).startswith(f"ERROR: {message}")


RUN_REFUSALS = [
    ("fix 2 all heat 1 1.0 region empty", "Fix heat group has no atoms"),
    ("fix 2 all ehex 1 1.0 region empty", "Fix ehex error mass of region is close to zero"),
    ("fix 2 all heat 1 -1000000.0", "Fix heat kinetic energy went negative"),
    ("fix 2 all ehex 1 1.0 constrain", "Fix ehex was configured with keyword constrain, but shake/rattle "
                                       "was not defined"),
]


@pytest.mark.parametrize("line, message", RUN_REFUSALS, ids=[m for _, m in RUN_REFUSALS])
def test_run_refusals(tmp_cwd, line, message):
    text = LIQUID.format(fixes="region empty block INF INF INF INF 100 101 units box\n" + line,
                         extra="").replace("run 100", "run 2")
    assert _lammps_error(text).startswith(f"ERROR: {message}")
    assert script_error(write(tmp_cwd, text)).endswith(f"run: {message}")


def test_ehex_negative_energy_message_has_the_factor(tmp_cwd):
    text = LIQUID.format(fixes="fix 2 all ehex 1 -1000000.0", extra="").replace("run 100", "run 2")
    expected = _lammps_error(text)
    assert expected.startswith("ERROR: Fix ehex kinetic energy went negative: ")
    ours = script_error(write(tmp_cwd, text))
    assert ours.split("run: ")[1] == expected.split("ERROR: ")[1].split(" (src/")[0]


def test_reference_backend_equals_cpu(tmp_path):
    """The reference backend (numpy primitives, heat's scale program interpreted) against cpu.
    Not fix heat with a region: it tests positions as stored, as LAMMPS does, and the reference
    backend never wraps them in a periodic box (it builds no lists), so membership differs."""
    text = LIQUID.format(fixes="fix 2 all thermal/conductivity 10 z 12 swap 2\nfix 3 all viscosity 10 x z 12\n"
                               "fix 4 all heat 1 -3.0\nfix 5 all heat 2 3.0\n"
                               "fix 6 all ehex 1 2.0 region cold",
                         extra="f_2 f_3 f_4 f_5 f_6").replace("run 100", "run 30")
    text = text.replace("block 0 3 0 3 0 12", "block 0 2 0 2 0 12")  # 192 atoms: the reference is O(N^2)
    runs = [mdgpu_run(tmp_path, text, backend=b) for b in ("reference", "cpu")]
    for key in ("Temp", "TotEng", "Press", "f_2", "f_3", "f_4", "f_5", "f_6"):
        np.testing.assert_allclose(runs[0].thermo[key], runs[1].thermo[key], rtol=1e-10, atol=1e-12, err_msg=key)


def test_ave_chunk_array_in_a_variable_equals_lammps(tmp_path):
    """The temperature difference of LAMMPS's KAPPA examples: f_ID[i][3] of fix ave/chunk in an
    equal-style variable, printed every Nfreq steps, with the swaps driving it."""
    fixes = """fix 2 all thermal/conductivity 10 z 12
compute ke all ke/atom
variable temp atom c_ke/1.5
compute layers all chunk/atom bin/1d z lower 0.0833333333333 units reduced
fix 4 all ave/chunk 10 2 20 layers v_temp
variable tdiff equal f_4[7][3]-f_4[1][3]"""
    ref, ours = _rows_both(tmp_path, LIQUID.format(fixes=fixes, extra="f_2 v_tdiff"))
    assert len(ref) == 7
    assert ours == ref
    assert float(ref[-1].split()[-1]) != 0.0
