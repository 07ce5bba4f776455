"""fix npt / nph on triclinic boxes (tri, xy xz yz, the scalexy/xz/yz tilt scaling) against
LAMMPS in the same process: the first 100 printed rows character for character and LAMMPS's
neighbour-build count, the reference backend against cpu, LAMMPS's refusals and flip no (the
flip itself is in test_flip.py). The cuda backend's re-grid of a shrinking box is in cuda_sim_nptlong.py (run
under the CUDA simulator by test_cuda_simulator.py)."""
import os

import numpy as np
import pytest

import mdgpu
from conftest import INPUTS, lammps_run, mdgpu_run, script_error, write
from test_npt import thermo_rows

NPT_TRI = os.path.join(INPUTS, "in.npt_tri")


def builds(text):
    return [line for line in text.splitlines() if line.startswith(("Neighbor list builds", "Dangerous builds"))]


# Thermo every 2 steps: the rows first differ (last digit of an off-diagonal pressure, from
# last-bit differences in the force sums growing chaotically) between steps 282 and 490 for
# these inputs (near-zero values show the most digits), so the 100 rows compared end at step 198.
@pytest.mark.parametrize("fix", [
    "npt temp 1.2 1.2 0.5 tri 1.0 1.0 2.0",
    "npt temp 1.2 1.2 0.5 aniso 1.0 1.0 2.0",      # tilts follow their lengths (scale defaults)
    "npt temp 1.2 1.2 0.5 x 1.0 1.0 2.0 y 2.0 2.0 2.0 z 1.0 1.0 2.0 xy 0.2 0.2 2.0 yz -0.1 0.0 3.0 drag 0.5",
    "nph tri 1.0 1.5 2.0 couple xy pchain 2 scalexy no",
])
def test_npt_tri_rows_match_lammps(tmp_path, fix):
    v = {"steps": 200, "every": 2, "fix": fix}
    text = "".join(f'variable {k} index "{val}"\n' for k, val in v.items()) + open(NPT_TRI).read()
    lammps_run(text, log=str(tmp_path / "log.lammps")).close()
    sim = mdgpu.Simulation.from_lammps(NPT_TRI, variables=v, backend="cpu", log=str(tmp_path / "log.mdgpu"))
    sim.close()
    lt, mt = open(tmp_path / "log.lammps").read(), open(tmp_path / "log.mdgpu").read()
    ref, ours = thermo_rows(lt), thermo_rows(mt)
    assert len(ref) == len(ours) == 101
    assert ours[:100] == ref[:100]
    assert builds(mt) == builds(lt)
    assert sim.box.triclinic and sim.box.xy != 0.0


def test_2d_tri_matches_lammps(tmp_path):
    text = """
dimension 2
units lj
lattice sq 0.7
region box prism 0 10 0 8 -0.5 0.5 1.5 0 0
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.0 5511 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
fix 1 all npt temp 1.0 1.0 0.5 tri 0.5 0.5 1.0
fix 2 all enforce2d
thermo_style custom step temp pe press vol lx ly xy pxy ecouple econserve
thermo 4
run 200
"""
    lammps_run(text, log=str(tmp_path / "log.lammps")).close()
    mdgpu_run(tmp_path, text, log=str(tmp_path / "log.mdgpu")).close()
    ref = thermo_rows(open(tmp_path / "log.lammps").read())
    ours = thermo_rows(open(tmp_path / "log.mdgpu").read())
    assert len(ref) == 51 and ours == ref


SMALL_TRI = """
units lj
lattice fcc 0.8442
region box prism 0 3 0 3 0 4 0.5 -0.3 0.2
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.5 4711 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
pair_modify tail yes
{fix}
thermo 10
run 30
"""


@pytest.mark.parametrize("fix", [
    "fix 1 all npt temp 1.2 1.2 0.5 tri 2.0 2.0 1.0",
    "fix 1 all nph x 1.0 3.0 1.0 xz 0.5 0.5 1.0 yz 0 0 1.0 mtk no",
])
def test_reference_backend_equals_cpu(tmp_path, fix):
    text = SMALL_TRI.format(fix=fix)
    a = mdgpu_run(tmp_path, text, backend="reference")
    b = mdgpu_run(tmp_path, text, backend="cpu")
    for k in ("xy", "xz", "yz"):
        assert abs(getattr(a.box, k) - getattr(b.box, k)) <= 1e-11
    np.testing.assert_allclose(a.box.lo, b.box.lo, rtol=0, atol=1e-11)
    np.testing.assert_allclose(a.box.hi, b.box.hi, rtol=0, atol=1e-11)
    def unwrapped(sim):  # the reference backend never rebuilds, so it never wraps
        st = sim.state
        return st.unwrapped()[np.argsort(st.ids)]
    np.testing.assert_allclose(unwrapped(a), unwrapped(b), rtol=0, atol=1e-9)
    np.testing.assert_allclose(a.velocities, b.velocities, rtol=0, atol=1e-9)
    assert abs(b.box.xz - (-0.3 * 1.6796)) > 1e-3 or abs(b.box.yz - 0.2 * 1.6796) > 1e-3  # the tilts moved


PRISM = "units lj\n{dim}lattice {lat}\n{bnd}region box prism 0 3 0 3 {z} {tilt}\ncreate_box 1 box\n" \
        "create_atoms 1 box\nmass 1 1.0\npair_style lj/cut 2.5\npair_coeff 1 1 1.0 1.0\n"


@pytest.mark.parametrize("setup,tilt,fix,message", [
    ("", "0.5 0 0", "fix 1 all npt temp 1 1 0.5 iso 1 1 1 xy 0 0 1 scalexy yes",
     "Cannot use fix npt with both xy dynamics and xy scaling"),
    ("", "0 0.5 0", "fix 1 all npt temp 1 1 0.5 tri 1 1 1 scalexz yes yz 0 0 1",
     "Cannot use fix npt with both xz dynamics and xz scaling"),
    ("", "0 0 0", "fix 1 all npt temp 1 1 0.5 tri 1 1 1 xz 0 0 -1", "Fix npt damping parameters must be > 0.0"),
    ("boundary p p f\n", "0 0 0.5", "fix 1 all npt temp 1 1 0.5 x 1 1 1 yz 0 0 1",
     "Cannot use fix npt on a 2nd non-periodic dimension"),
    ("boundary p f p\n", "0.5 0 0", "fix 1 all nph x 1 1 1 xy 0 0 1",
     "Cannot use fix nph on a 2nd non-periodic dimension"),
    ("2d", "0.5 0 0", "fix 1 all npt temp 1 1 0.5 x 1 1 1 xz 0 0 1", "Invalid fix npt command for a 2d simulation"),
])
def test_triclinic_refusals_match_lammps(tmp_path, setup, tilt, fix, message):
    two = setup == "2d"
    text = PRISM.format(dim="dimension 2\n" if two else "", lat="sq 0.8" if two else "fcc 0.8442",
                        bnd="" if two else setup, z="-0.5 0.5" if two else "0 3", tilt=tilt)
    path = write(tmp_path, text + fix + "\n")
    err = script_error(path)
    assert err.endswith(message), err
    with pytest.raises(Exception) as lerr:
        lammps_run(text + fix + "\n")
    assert message in str(lerr.value), str(lerr.value)


def test_flip_no_runs_as_lammps(tmp_path):
    """A shear stress drives xy past 0.6 lx: with flip no both engines keep the tilted box
    and print the same rows (the flip itself: test_flip.py)."""
    text = """
units lj
lattice fcc 0.8442
region box prism 0 4 0 4 0 4 1.9 0 0
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.2 1234 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
fix 1 all npt temp 1.2 1.2 0.5 x 1.0 1.0 1.0 y 1.0 1.0 1.0 z 1.0 1.0 1.0 xy -3.0 -3.0 0.5{flip}
thermo_style custom step temp pe press vol xy pxy econserve
thermo 10
run 300
"""
    no = text.format(flip=" flip no")
    lammps_run(no, log=str(tmp_path / "log.lammps")).close()
    sim = mdgpu_run(tmp_path, no, log=str(tmp_path / "log.mdgpu"))
    ref = thermo_rows(open(tmp_path / "log.lammps").read())
    ours = thermo_rows(open(tmp_path / "log.mdgpu").read())
    assert len(ref) == 31 and ours == ref
    assert sim.box.xy > 0.6 * sim.box.lengths[0]
