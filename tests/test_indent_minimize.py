"""fix indent during a minimisation, against LAMMPS: a 2-D LJ slab (196 atoms, hex lattice,
bottom rows held by setforce, enforce2d) relaxed, then pressed by a spherical indenter and
relaxed again. With ``fix_modify energy yes`` the indenter's energy is part of the energy the
line search minimises and the energy tolerance compares (LAMMPS's Min::energy_force reads the
pe compute, which sums the fixes' energies); without it only the pair energy is."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import write
from test_minimize import run_both

SLAB = """
dimension     2
boundary      p s p
atom_style    atomic
neighbor      0.3 bin
neigh_modify  delay 5
lattice       hex 0.9
region        box block 0 14 0 7 -0.25 0.25
create_box    2 box
create_atoms  1 box
mass          * 1.0
pair_style    lj/cut 2.5
pair_coeff    * * 1.0 1.0 2.5
region        1 block INF INF INF 1.25 INF INF
group         lower region 1
group         mobile subtract all lower
set           group lower type 2
fix           2 lower setforce 0.0 0.0 0.0
fix           5 all enforce2d
min_style     ${style}
thermo        5
minimize      1.0e-6 1.0e-6 1000 1000
variable      k equal 1000.0/xlat
variable      yc equal 17.5+0.0*step
fix           4 all indent $k sphere 7 ${ypos} 0 5.0
fix_modify    4 energy ${energy}
thermo_style  custom step pe etotal f_4 f_4[1] f_4[2] press
thermo_modify format float %20.15g
minimize      1.0e-6 1.0e-6 1000 1000
"""

# (min style, indenter height (lattice units, or the variable v_yc in box units), energy yes|no)
# No sd case: sd's first relaxation of this slab amplifies last-bit differences of the energy
# sums (LAMMPS against itself with neigh_modify binsize 0.7: 1 ulp at step 1, 1e-10 at step
# 45, 3e-7 at step 65), so its stopping step is a property of the summation order.
CASES = [
    ("cg", "9.0", "yes"),
    ("cg", "v_yc", "yes"),
    ("fire", "9.0", "yes"),
    ("cg", "9.0", "no"),
]


@pytest.mark.parametrize("style,ypos,energy", CASES, ids=["-".join(c) for c in CASES])
def test_indent_minimize_matches_lammps(tmp_path, style, ypos, energy):
    path = write(tmp_path, SLAB)
    (lrows, lstats), (mrows, mstats) = run_both(
        tmp_path, path, {"style": style, "ypos": ypos, "energy": energy})
    # without the indenter's energy LAMMPS's line search stalls at once: two rows
    assert len(lrows) > (3 if energy == "yes" else 1)
    for key in ("Stopping criterion", "Iterations, force evaluations"):
        assert mstats[key] == lstats[key], key
    np.testing.assert_allclose(mstats["energies"], lstats["energies"], rtol=1e-11)
    assert len(mrows) == len(lrows)
    for mrow, lrow in zip(mrows, lrows):
        np.testing.assert_allclose([float(v) for v in mrow.split()], [float(v) for v in lrow.split()],
                                   rtol=1e-10, atol=1e-10)
