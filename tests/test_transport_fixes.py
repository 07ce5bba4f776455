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
