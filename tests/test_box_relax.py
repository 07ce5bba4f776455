"""fix box/relax with minimize against LAMMPS (the lammps module, same inputs of our own): an fcc
LJ crystal with a vacancy at a wrong lattice constant relaxed iso, aniso with a target
pressure, a deviatoric x/y target, a sheared (prism) box with tri; cg and sd, the quadratic,
backtrack and forcezero line searches: stopping criterion, iterations and force evaluations,
energies (box term included), the final box and every printed row (f_ID, the box's energy
term, among them). LAMMPS's refusals as
one-line errors; the cuda backend under the simulator is tests/cuda_sim_boxrelax.py."""
import numpy as np
import pytest

import mdgpu
from mdgpu.lammps_engine import new_lammps

from conftest import script_error, write
from test_minimize import parse_log

CRYSTAL = """
units lj
atom_style atomic
lattice fcc 1.0
region box {region}
create_box 1 box
create_atoms 1 box
mass 1 1.0
group gone id 1
delete_atoms group gone
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
pair_modify tail {tail}
neighbor 0.3 bin
fix br all box/relax {relax}
thermo_style custom step pe press vol lx ly lz xy xz yz f_br
thermo 5
min_style {style}
min_modify line {line}
minimize {etol} 0.0 {iters} 10000
"""
BLOCK = "block 0 4 0 4 0 4"
PRISM = "prism 0 4 0 4 0 4 0.3 0.2 0.1"

# (region, relax, style, line, etol, iters, tail)
CASES = {
    "iso-cg": (BLOCK, "iso 0.0 vmax 0.001", "cg", "quadratic", 1e-8, 200, "no"),
    "aniso-cg": (BLOCK, "aniso 1.5 vmax 0.001", "cg", "quadratic", 1e-6, 200, "no"),
    "iso-sd-tail": (BLOCK, "iso 0.5 vmax 0.001", "sd", "quadratic", 1e-8, 40, "yes"),
    "xy-deviatoric-backtrack": (BLOCK, "x 1.0 y 2.0 vmax 0.001", "cg", "backtrack", 1e-8, 40, "no"),
    "iso-forcezero-partial": (BLOCK, "iso 0.0 vmax 0.001 dilate partial", "cg", "forcezero", 1e-8, 40, "no"),
    "tri-cg": (PRISM, "tri 0.0 vmax 0.001", "cg", "quadratic", 1e-8, 40, "no"),
    "tri-deviatoric-sd-nreset": (PRISM, "tri 1.0 x 2.0 xz 0.4 vmax 0.001 nreset 7", "sd", "backtrack", 1e-8, 40,
                                 "no"),
    "couple-xy-fixedpoint": (BLOCK, "aniso 1.0 couple xy vmax 0.002 fixedpoint 0 0 0", "cg", "quadratic",
                             1e-6, 60, "no"),
}


def run_both(tmp_path, text):
    path = write(tmp_path, text)
    lmp_log, md_log = str(tmp_path / "lammps.log"), str(tmp_path / "mdgpu.log")
    lmp = new_lammps(log=lmp_log)
    lmp.file(path)
    boxlo, boxhi, xy, yz, xz = lmp.extract_box()[:5]
    lmp.close()
    sim = mdgpu.Simulation.from_lammps(path, backend="cpu", log=md_log)
    b = sim.state.box
    mbox = np.r_[b.lo, b.hi, b.xy, b.yz, b.xz]
    sim.close()
    return parse_log(lmp_log), parse_log(md_log), np.r_[boxlo, boxhi, xy, yz, xz], mbox


@pytest.mark.parametrize("name", list(CASES))
def test_box_relax_matches_lammps(tmp_path, name):
    region, relax, style, line, etol, iters, tail = CASES[name]
    text = CRYSTAL.format(region=region, relax=relax, style=style, line=line, etol=etol, iters=iters, tail=tail)
    (lrows, lstats), (mrows, mstats), lbox, mbox = run_both(tmp_path, text)
    assert len(lrows) > 3
    for key in ("Stopping criterion", "Iterations, force evaluations"):
        assert mstats[key] == lstats[key], key
    np.testing.assert_allclose(mstats["energies"], lstats["energies"], rtol=1e-11)
    # the box moved, and to LAMMPS's box (lo, hi, tilts)
    assert abs(lbox[3] - lbox[0] - 4 * 1.5874010519681994) > 1e-3
    np.testing.assert_allclose(mbox, lbox, rtol=0, atol=1e-10)
    assert mrows == lrows


FLAT = """
units lj
dimension 2
atom_style atomic
lattice hex 0.8
region box block 0 6 0 4 -0.5 0.5
create_box 1 box
create_atoms 1 box
mass 1 1.0
group gone id 1
delete_atoms group gone
region half block 0 3 INF INF INF INF
group left region half
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
neighbor 0.3 bin
fix br {group} box/relax {relax}
fix 2d all enforce2d
thermo_style custom step pe press vol lx ly f_br
thermo 5
minimize 1e-8 0.0 40 10000
"""


@pytest.mark.parametrize("group,relax", [("all", "iso 0.0 vmax 0.001"),
                                         ("left", "aniso 0.3 vmax 0.001 dilate partial")])
def test_box_relax_2d_matches_lammps(tmp_path, group, relax):
    """2-D: x and y only (the area is the volume); dilate partial moves only the group."""
    (lrows, lstats), (mrows, mstats), lbox, mbox = run_both(tmp_path, FLAT.format(group=group, relax=relax))
    for key in ("Stopping criterion", "Iterations, force evaluations"):
        assert mstats[key] == lstats[key], key
    np.testing.assert_allclose(mstats["energies"], lstats["energies"], rtol=1e-11)
    np.testing.assert_allclose(mbox, lbox, rtol=0, atol=1e-10)
    assert mbox[5] == -mbox[2]  # z untouched
    assert len(mrows) > 3 and mrows == lrows


def test_box_relax_without_minimize_does_nothing(tmp_path):
    """In a run the fix has no effect (LAMMPS's box/relax only acts in min_energy)."""
    text = CRYSTAL.split("fix br")[0] + ("velocity all create 1.0 5\nfix br all box/relax iso 0.0\n"
                                         "fix 1 all nve\nrun 2\n")
    text = text.format(region=BLOCK, tail="no")
    path = write(tmp_path, text)
    lmp = new_lammps()
    lmp.file(path)
    boxlo, boxhi = lmp.extract_box()[:2]
    pe = lmp.get_thermo("pe")
    lmp.close()
    sim = mdgpu.Simulation.from_lammps(path, backend="reference")
    np.testing.assert_array_equal(sim.state.box.lo, boxlo)
    np.testing.assert_array_equal(sim.state.box.hi, boxhi)
    np.testing.assert_allclose(sim.thermo["E_pair"][-1], pe, rtol=1e-12)


SMALL = """
units lj
{dim}
boundary {boundary}
lattice {lattice} 0.9
region box {region}
create_box 1 box
create_atoms 1 box
mass 1 1.0
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
{fix}
{more}
"""


@pytest.mark.parametrize("dim,boundary,region,fix,more,error", [
    ("", "p p p", BLOCK, "fix br all box/relax iso 0.0", "min_style fire\nminimize 0 1e-6 10 100",
     "Cannot use a damped dynamics min style with fix box/relax"),
    ("", "p p p", BLOCK, "fix br all box/relax aniso 0.0", "min_style quickmin\nminimize 0 1e-6 10 100",
     "Cannot use a damped dynamics min style with fix box/relax"),
    ("", "p p f", BLOCK, "fix br all box/relax iso 0.0", "",
     "Cannot use fix box/relax with non-periodic z dimension"),
    ("dimension 2", "p p p", "block 0 4 0 4 -0.5 0.5", "fix br all box/relax z 0.0", "",
     "Fix box/relax z not allowed for a 2d simulation"),
    ("", "p p p", BLOCK, "fix br all box/relax tri 0.0", "",
     "Cannot specify Pxy/Pxz/Pyz in fix box/relax with non-triclinic box"),
    ("", "p p p", BLOCK, "fix br all box/relax iso 0.0 vmax 0.0", "", "Fix box/relax vmax value 0 must be > 0"),
    ("", "p p p", BLOCK, "fix br all box/relax x 1.0 y 2.0 couple xy", "",
     "Fix box/relax pressure for x and y must be the same with couple xy"),
    ("", "p p p", BLOCK, "fix br all box/relax x 1.0 couple xyz", "",
     "Invalid fix box/relax command pressure settings"),
    ("", "p p p", BLOCK, "fix br all box/relax iso 0.0 foo 1", "", "Unknown fix box/relax keyword foo"),
    ("", "p p p", BLOCK, "fix br all box/relax iso 0.0", "compute ke all ke\nfix_modify br temp ke",
     "Fix_modify br temperature compute ke does not compute temperature"),
    ("", "p p p", BLOCK, "fix br all box/relax iso 0.0 dilate some", "",
     "Illegal fix box/relax dilate command: some unkown"),
])
def test_refusals_as_lammps(tmp_path, dim, boundary, region, fix, more, error):
    lattice = "sq" if dim else "fcc"
    path = write(tmp_path, SMALL.format(dim=dim, boundary=boundary, lattice=lattice, region=region, fix=fix,
                                        more=more))
    lmp = new_lammps()
    with pytest.raises(Exception) as lerr:
        lmp.file(path)
    lmp.close()
    assert error in str(lerr.value)
    assert script_error(path).endswith(error)


def test_reference_equals_cpu(tmp_path):
    """The numpy oracle and the cpu backend relax a small crystal alike (aniso, tail on)."""
    text = CRYSTAL.format(region="block 0 2 0 2 0 2", relax="aniso 0.5 vmax 0.002", style="cg",
                          line="quadratic", etol=1e-10, iters=10, tail="yes")
    path = write(tmp_path, text)
    ref, cpu = (mdgpu.Simulation.from_lammps(path, backend=b) for b in ("reference", "cpu"))
    assert ref.step == cpu.step == 10
    for key in cpu.thermo:
        np.testing.assert_allclose(ref.thermo[key], cpu.thermo[key], rtol=1e-11, atol=1e-13, err_msg=key)
    assert abs(cpu.state.box.lengths[0] - 2 * 1.5874010519681994) > 1e-3
    np.testing.assert_allclose(ref.state.box.hi, cpu.state.box.hi, rtol=0, atol=1e-12)
