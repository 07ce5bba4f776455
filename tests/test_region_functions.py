"""Group functions with a region argument (LAMMPS's region functions: count(g,r), mass(g,r),
xcm(g,dim,r), vcm(g,dim,r), fcm(g,dim,r), bound(g,xmin,r), gyration(g,r), ke(g,r)) against
LAMMPS on the same run: the values of equal-style variables printed every 10 steps."""
import numpy as np
import pytest

import mdgpu
from conftest import lammps_run, mdgpu_run

SCRIPT = """
units           lj
atom_style      atomic
lattice         fcc 0.8442
region          box block 0 4 0 4 0 4
create_box      2 box
create_atoms    1 box
set             type 1 type/fraction 2 0.3 777
mass            1 1.0
mass            2 2.5
velocity        all create 2.0 4928 loop geom
pair_style      lj/cut 2.5
pair_coeff      * * 1.0 1.0 2.5
fix             1 all nve
group           heavy type 2
region          slab block INF INF INF INF 1 4 units lattice
region          ball sphere 3 3 3 2.5 side out
variable        c equal count(all,slab)
variable        m equal mass(heavy,slab)
variable        x equal xcm(all,x,slab)
variable        vy equal vcm(heavy,y,ball)
variable        fz equal fcm(all,z,slab)
variable        lo equal bound(heavy,xmin,ball)
variable        hi equal bound(all,zmax,slab)
variable        g equal gyration(heavy,ball)
variable        k equal ke(all,slab)
thermo_style    custom step v_c v_m v_x v_vy v_fz v_lo v_hi v_g v_k
thermo_modify   format float %.15g
thermo          10
run             50
"""

COLUMNS = ("v_c", "v_m", "v_x", "v_vy", "v_fz", "v_lo", "v_hi", "v_g", "v_k")


def test_region_functions_equal_lammps(tmp_path):
    sim = mdgpu_run(tmp_path, SCRIPT)
    ours = {c: np.asarray(sim.thermo[c], dtype=float) for c in COLUMNS}
    log = str(tmp_path / "log.lammps")
    lammps_run(SCRIPT, log=log).close()
    from lammps.formats import LogFile
    theirs = LogFile(log).runs[0]
    assert list(theirs["Step"]) == [0, 10, 20, 30, 40, 50]
    for c in COLUMNS:
        want = np.asarray(theirs[c], dtype=float)
        assert len(ours[c]) == len(want), c
        # sums in a different atom order: equal to the last few bits
        np.testing.assert_allclose(ours[c], want, rtol=1e-11, atol=1e-12, err_msg=c)
    assert ours["v_c"][0] == 192 and 0 < ours["v_c"].min()  # the slab holds 3 of the 4 layers


@pytest.mark.parametrize("formula,message", [
    ("count(all,nowhere)", "Region nowhere in variable formula does not exist"),
    ("xcm(all,q,slab)", "Invalid xcm() function in variable formula"),
    ("bound(all,top,slab)", "Invalid bound() function in variable formula"),
])
def test_region_function_refusals(tmp_path, formula, message):
    text = SCRIPT.replace("thermo_style    custom", f"variable bad equal {formula}\nthermo_style    custom")
    text = text.replace("v_k\n", "v_k v_bad\n")
    with pytest.raises(mdgpu.MdgpuError) as err:
        mdgpu_run(tmp_path, text)
    assert message in str(err.value)
