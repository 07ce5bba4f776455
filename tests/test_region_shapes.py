"""region cone, ellipsoid, union and intersect against LAMMPS (the lammps module, in the same
test): the atoms create_atoms makes in them (lattice and random, ids and positions), group
region counts and delete_atoms region, side out and units lattice (a lattice whose x, y and z
spacings differ), LAMMPS's INF/EDGE reading of a cone, fix wall/region on a cone and on
union/intersect regions (the printed thermo rows equal LAMMPS's), and the refusals as LAMMPS's
one-line errors. The cuda backend's cone wall kernel runs under the CUDA simulator in
cuda_sim_regions.py (run by test_cuda_simulator.py)."""
import re

import numpy as np
import pytest

import mdgpu
from mdgpu.errors import NotSupportedError
from conftest import lammps_by_id, lammps_run, mdgpu_run, script_error, write
from test_lammps_agreement import _thermo_rows

# fcc oriented so the x, y spacings (1.414 a) differ from z's (a): units lattice scales each
# region argument with its own dimension's spacing
ORIENTED = """
units lj
lattice fcc 0.8442 orient x 1 1 0 orient y -1 1 0 orient z 0 0 1
region box block 0 5 0 5 0 5
create_box 1 box
mass 1 1.0
region s1 sphere 3 3 3 2.0 units box
region b1 block 1 3 1 3 1 3
{regions}
"""

REGIONS = {
    "cone-z": "region r cone z 2.5 2.5 0.5 2.0 0.5 4.5",
    "cone-x-edge": "region r cone x 2.5 2.0 2.0 0.3 EDGE 2",  # LAMMPS: lo EDGE takes hi from the box
    "cone-y-inf": "region r cone y 2 2.5 1.5 0.5 1 INF",  # LAMMPS: a y axis's hi INF is the box's
    "cone-z-inf-box": "region r cone z 2 2 0.5 2 INF 4 units box",
    "cone-out": "region r cone z 2.5 2.5 0.5 2.0 0.5 4.5 side out",
    "ellipsoid": "region r ellipsoid 2.5 2.5 2.5 2 1.5 1.0",
    "ellipsoid-box-out": "region r ellipsoid 2.5 2.5 2.5 2 1.5 1.0 units box side out",
    "union": "region r union 2 s1 b1",
    "union-out": "region r union 2 s1 b1 side out",
    "intersect-sides": "region c1 cone z 2.5 2.5 0.5 2.0 0.5 4.5 side out\nregion r intersect 2 c1 s1",
    "intersect-out": "region e ellipsoid 2.5 2.5 2.5 2 1.5 1.0 side out\nregion r intersect 3 e b1 s1 side out",
    "nested": "region u union 2 s1 b1\nregion c cone x 2.5 2.5 0.2 2.5 0 5\nregion r intersect 2 u c",
}


def _both(tmp_path, text):
    lmp = lammps_run(text)
    ref = lammps_by_id(lmp, "x"), lmp.get_natoms()
    lmp.close()
    sim = mdgpu_run(tmp_path, text)
    return ref, sim


@pytest.mark.parametrize("name", list(REGIONS))
def test_create_atoms_in_region_equals_lammps(tmp_path, name):
    """Lattice points kept in the region: the same atoms (ids in order) at the same positions."""
    text = ORIENTED.format(regions=REGIONS[name]) + "create_atoms 1 region r\n"
    (xl, nl), sim = _both(tmp_path, text)
    assert 0 < nl < 1000 or name.endswith("out")  # the region neither empty nor everything
    assert len(sim.positions) == nl
    np.testing.assert_array_equal(sim.positions, xl)


@pytest.mark.parametrize("name", ["cone-z", "ellipsoid", "union", "intersect-sides"])
def test_create_atoms_random_in_region_equals_lammps(tmp_path, name):
    """Random insertion draws in the region's bounding box (LAMMPS's extent and bboxflag
    rules): the same draws give the same atoms."""
    text = ORIENTED.format(regions=REGIONS[name]) + "create_atoms 1 random 40 4821 r\n"
    (xl, nl), sim = _both(tmp_path, text)
    assert nl == 40
    np.testing.assert_allclose(sim.positions, xl, rtol=0, atol=1e-12)


COUNTS = ORIENTED + """
create_atoms 1 box
group g region r
variable ng equal count(g)
delete_atoms region r2
variable n equal count(all)
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0
thermo_style custom step temp atoms v_ng v_n
run 0
"""


@pytest.mark.parametrize("name,r2", [("cone-y-inf", "region r2 ellipsoid 2 2 2 1.5 1.0 2.0 side out"),
                                     ("intersect-out", "region r2 cone x 2 2 1.0 2.0 1 4"),
                                     ("nested", "region r2 union 2 b1 s1 side out")])
def test_group_and_delete_atoms_region_equal_lammps(tmp_path, name, r2):
    text = COUNTS.format(regions=REGIONS[name] + "\n" + r2)
    lmp_log = str(tmp_path / "log.lammps")
    lammps_run(text, log=lmp_log).close()
    ours = tmp_path / "log.mdgpu"
    mdgpu_run(tmp_path, text, log=str(ours)).close()
    ref = _thermo_rows(open(lmp_log).read())
    assert _thermo_rows(ours.read_text()) == ref
    _step, _temp, atoms, ngroup, nleft = (float(v) for v in ref[1].split())
    assert ngroup > 0 and nleft == atoms > 0


# an LJ gas on a simple-cubic lattice inside (or outside) the wall region (as test_walls_more)
GAS = """
units lj
lattice sc 0.4
region box block -4 4 -4 4 -4 4
create_box 1 box
{start}
create_atoms 1 region start
mass 1 1.0
velocity all create 1.0 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
{wall}
fix 1 all nve
fix 2 all wall/region wall {style}
fix_modify 2 energy yes
thermo_style custom step temp pe etotal press f_2 f_2[1] f_2[2] f_2[3]
thermo 5
run 100
"""
WALLS = {
    "cone-z-in": ("region start cone z 0 0 1.0 2.5 -3 3", "region wall cone z 0 0 2.0 3.5 -3.8 3.8",
                  "lj93 1.0 1.0 2.5"),
    "cone-x-in": ("region start cone x 0.2 0 2.6 0.8 -3 3", "region wall cone x 0.2 0 3.6 1.6 -3.7 3.7",
                  "harmonic 10.0 1.0 1.3"),
    "cone-x-out": ("region start cone x 0.5 0.3 1.5 2.2 -2.8 2.8 side out",
                   "region wall cone x 0.5 0.3 0.5 1.2 -1.8 1.8 side out", "harmonic 5.0 1.0 1.5"),
    "cone-y-out": ("region start cone y 0.5 0.3 1.5 2.2 -2.8 2.8 side out",
                   "region wall cone y 0.5 0.3 1.2 0.4 -1.8 1.8 side out", "lj126 1.0 1.0 2.5"),
    # a zero upper radius: LAMMPS's hi-end segment is degenerate (0/0), its exterior contacts vanish
    "cone-y-point-out": ("region start cone y 0.5 0.3 1.5 2.2 -2.8 2.8 side out",
                         "region wall cone y 0.5 0.3 1.2 0.0 -1.8 1.8 side out", "lj126 1.0 1.0 2.5"),
    "cone-z-tip-out": ("region start cone z 0 0 0.0 2.2 -2.5 2.5 side out",
                       "region wall cone z 0 0 0.0 1.4 -1.6 1.6 side out", "morse 1.0 2.0 1.0 2.5"),
    "union-in": ("region a sphere -1.2 0 0 1.4\nregion b sphere 1.2 0 0 1.2\nregion start union 2 a b",
                 "region c sphere -1.2 0 0 2.6\nregion d cone x 0 0 2.4 1.6 -1.0 3.0\nregion wall union 2 c d",
                 "lj93 1.0 1.0 2.5"),
    "intersect-in": ("region a block -2.6 2.6 -2.6 2.6 -2.6 2.6\nregion b sphere 0 0 0 3.4\n"
                     "region start intersect 2 a b",
                     "region c block -3.5 3.5 -3.5 3.5 -3.5 3.5\nregion d sphere 0 0 0 4.2\n"
                     "region wall intersect 2 c d",
                     "lj93 1.0 1.0 2.5"),
    "intersect-out": ("region start sphere 0 0 0 2.6 side out",
                      "region c cone z 0 0 0.5 1.5 -1.5 1.5\nregion d block -1 1 -1 1 -1 1\n"
                      "region wall intersect 2 c d side out", "lj93 1.0 1.0 2.5"),
    # a sphere with a hole along z: one sub-region side out inside the intersection
    "intersect-hole": ("region a sphere 0 0 0 2.8\nregion b cylinder z 0 0 1.8 INF INF side out\n"
                       "region start intersect 2 a b",
                       "region c sphere 0 0 0 3.6\nregion d cylinder z 0 0 1.0 INF INF side out\n"
                       "region wall intersect 2 c d", "lj126 1.0 1.0 2.5"),
}


def _rows_both(tmp_path, text, backend="cpu"):
    lmp_log = str(tmp_path / "log.lammps")
    lammps_run(text, log=lmp_log).close()
    ours = tmp_path / "log.mdgpu"
    mdgpu_run(tmp_path, text, backend=backend, log=str(ours)).close()
    return _thermo_rows(open(lmp_log).read()), _thermo_rows(ours.read_text())


@pytest.mark.parametrize("name", list(WALLS))
def test_wall_region_rows_equal_lammps(tmp_path, name):
    start, wall, style = WALLS[name]
    ref, ours = _rows_both(tmp_path, GAS.format(start=start, wall=wall, style=style))
    assert len(ref) == 22  # header + 21 rows
    assert ours == ref
    acts = any(abs(float(r.split()[5])) > 1e-6 for r in ref[1:])
    assert acts != (name == "cone-y-point-out")  # the wall acts (but for LAMMPS's degenerate one)


def test_reference_backend_compound_wall_equals_lammps(tmp_path):
    """The reference backend (the test oracle) runs the same host loops: its rows too."""
    start, wall, style = WALLS["intersect-hole"]
    text = GAS.format(start=start, wall=wall, style=style).replace("run 100", "run 10")
    ref, ours = _rows_both(tmp_path, text, backend="reference")
    assert len(ref) == 4 and ours == ref


BOX = """
units lj
lattice fcc 0.8442
region box block 0 4 0 4 0 4
create_box 1 box
create_atoms 1 box
mass 1 1.0
region s1 sphere 2 2 2 1
{cmd}
"""


@pytest.mark.parametrize("cmd", [
    "region c cone q 1 1 1 2 0 3",
    "region c cone z 1 1 -1 2 0 3",
    "region c cone z 1 1 1 -2 0 3",
    "region c cone z 1 1 0 0 0 3",
    "region c cone z 1 1 1 2 3 3",
    "region c cone z 1 1 1 2 3 0",
    "region c cone z 1 1 1 2 0",
    "region c cone z 1 1 1 2 0 3 open 4",
    "region e ellipsoid 1 1 1 -1 1 1",
    "region e ellipsoid 1 1 1 1 1 -1",
    "region e ellipsoid 1 1 1 1 1",
    "region u union 1 s1",
    "region u union 1 s1 s1",
    "region u union 3 s1 s1",
    "region u union 2 s1 nope",
    "region u intersect 2 s1 nope",
    "region u intersect 0 s1 s1",
    "region u union 2 s1 s1 move NULL NULL NULL",
    "region u union 2 s1 s1\nregion s1 delete\ngroup g region u",
])
def test_refusals_are_lammps_errors(tmp_path, cmd):
    """The same one-line reason as LAMMPS's ERROR line (LAMMPS's text without its source tag)."""
    text = BOX.format(cmd=cmd)
    with pytest.raises(Exception) as err:
        lammps_run(text)
    lmp_msg = re.sub(r"\s*\(src/.*$", "", str(err.value).splitlines()[0]).replace("ERROR: ", "")
    ours = script_error(write(tmp_path, text))
    assert ours.endswith(lmp_msg), (ours, lmp_msg)


@pytest.mark.parametrize("cmd,what", [
    ("region c cone z 1 1 1 2 0 3 open 1", "region keyword open"),
    ("region e ellipsoid v_x 1 1 1 1 1", "region ellipsoid with a variable"),
    ("region w ellipsoid 2 2 2 3 3 3\nfix 2 all wall/region w lj93 1 1 1\nrun 0", "an ellipsoid region"),
    ("region w cone y 2 2 3 3 -1 5\nfix 2 all wall/region w lj93 1 1 1\nrun 0", "inside of a y-axis cone"),
    ("region w union 2 s1 s1 side out\nfix 2 all wall/region w lj93 1 1 1\nrun 0", "union region, side out"),
    ("region u union 2 s1 s1\nregion w intersect 2 u s1 side out\nfix 2 all wall/region w lj93 1 1 1\nrun 0",
     "intersect of union regions"),
])
def test_not_supported(tmp_path, cmd, what):
    """What mdgpu does not model (LAMMPS's open faces, variable ellipsoids) or will not copy
    (the LAMMPS wall bugs named in the messages) is refused in one line."""
    text = BOX.format(cmd=cmd)
    with pytest.raises(NotSupportedError) as err:
        mdgpu.Simulation.from_lammps(write(tmp_path, text), backend="cpu")
    assert what in str(err.value) and "is not supported by mdgpu" in str(err.value)
