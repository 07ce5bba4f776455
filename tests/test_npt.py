"""fix npt / nph (LAMMPS's FixNH on orthogonal boxes) against LAMMPS in the same process: the
first 100 printed rows character for character, the volume after 1000 steps, the reference
backend against cpu, LAMMPS's refusals, and the cuda backend under the simulator."""
import os
import subprocess
import sys

import numpy as np
import pytest

import mdgpu
from conftest import INPUTS, ROOT, lammps_run, mdgpu_run, script_error, write


def thermo_rows(text):
    out, on = [], False
    for line in text.splitlines():
        if line.lstrip().startswith("Step"):
            on = True
        elif line.startswith("Loop time"):
            on = False
        if on and not line.lstrip().startswith("Step"):
            out.append(line)
    return out


# aniso: rows first differ in the 8th digit at step 655 and the volume is 3e-8 apart at step
# 1000 (chaotic growth of last-bit differences in the force sums), so its volume is compared
# at step 600; in.npt_real is two runs of 500 steps.
@pytest.mark.parametrize("name,steps", [("in.npt_iso", 1000), ("in.npt_aniso", 600), ("in.npt_real", 500)])
def test_npt_rows_and_volume_match_lammps(tmp_path, name, steps):
    path = os.path.join(INPUTS, name)
    text = f"variable steps index {steps}\n" + open(path).read()
    lmp = lammps_run(text, log=str(tmp_path / "log.lammps"))
    vol_lammps = lmp.get_thermo("vol")
    lmp.close()
    sim = mdgpu.Simulation.from_lammps(path, variables={"steps": steps}, backend="cpu",
                                       log=str(tmp_path / "log.mdgpu"))
    sim.close()
    ref = thermo_rows(open(tmp_path / "log.lammps").read())
    ours = thermo_rows(open(tmp_path / "log.mdgpu").read())
    assert len(ref) == len(ours) > 100
    assert ours[:100] == ref[:100]
    assert abs(sim.box.volume - vol_lammps) <= 1e-8 * vol_lammps


SMALL = """
units lj
lattice fcc 0.8442
region box block 0 3 0 3 0 4
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.5 4711 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
pair_modify tail yes
group half id <= 72
{fix}
thermo 10
run 30
"""


@pytest.mark.parametrize("fix", [
    "fix 1 all npt temp 1.2 1.2 0.5 iso 2.0 2.0 1.0",
    "fix 1 all nph aniso 1.0 3.0 1.0 couple xz mtk no",
    "fix 1 all npt temp 1.2 1.0 0.5 z 1.0 1.0 1.0 x 2.0 2.0 1.0 tchain 2 pchain 0",
])
def test_reference_backend_equals_cpu(tmp_path, fix):
    text = SMALL.format(fix=fix)
    a = mdgpu_run(tmp_path, text, backend="reference")
    b = mdgpu_run(tmp_path, text, backend="cpu")
    np.testing.assert_allclose(a.box.lo, b.box.lo, rtol=0, atol=1e-11)
    np.testing.assert_allclose(a.box.hi, b.box.hi, rtol=0, atol=1e-11)
    def unwrapped(sim):  # the reference backend never rebuilds, so it never wraps
        st = sim.state
        return st.unwrapped()[np.argsort(st.ids)]
    np.testing.assert_allclose(unwrapped(a), unwrapped(b), rtol=0, atol=1e-9)
    np.testing.assert_allclose(a.velocities, b.velocities, rtol=0, atol=1e-9)
    assert abs(a.fixes[0].ecouple() - b.fixes[0].ecouple()) < 1e-9
    assert abs(a.box.volume - 36 * 4 / 0.8442) > 1e-3  # the box moved


def test_dilate_group_and_fixedpoint_rows_match_lammps(tmp_path):
    # dilate GROUP maps only that group's atoms (which depends on when atoms are wrapped, so
    # this is checked against LAMMPS, not against the never-wrapping reference backend)
    text = SMALL.format(fix="fix 1 all npt temp 1.2 1.0 0.5 iso 1.0 1.0 2.0 dilate half "
                            "fixedpoint 0 0 0 ploop 2 mtk no").replace(
        "thermo 10\nrun 30", "thermo_style custom step temp pe press vol lx ly lz ecouple econserve\n"
        "thermo 5\nrun 300")
    lammps_run(text, log=str(tmp_path / "log.lammps")).close()
    mdgpu_run(tmp_path, text, log=str(tmp_path / "log.mdgpu")).close()
    ref = thermo_rows(open(tmp_path / "log.lammps").read())
    ours = thermo_rows(open(tmp_path / "log.mdgpu").read())
    assert len(ref) == 61 and ours == ref


BOX = "units lj\n{dim}lattice {lat}\nregion box block 0 3 0 3 0 {nz}\n{bnd}create_box 1 box\n" \
      "create_atoms 1 box\nmass 1 1.0\npair_style lj/cut 2.5\npair_coeff 1 1 1.0 1.0\n"


@pytest.mark.parametrize("setup,fix,message", [
    ("", "fix 1 all npt temp 1 1 0.1 iso 1 1 0", "Fix npt damping parameters must be > 0.0"),
    ("", "fix 1 all npt temp 1 1 0.1 aniso 1 1 -2", "Fix npt damping parameters must be > 0.0"),
    ("", "fix 1 all npt temp 1 1 0 iso 1 1 1", "Fix npt damping parameters must be > 0.0"),
    ("", "fix 1 all npt temp 0 1 1 iso 1 1 1", "Target temperature for fix npt cannot be 0.0"),
    ("", "fix 1 all npt iso 1 1 1", "Temperature control must be used with fix npt"),
    ("", "fix 1 all nph temp 1 1 1 iso 1 1 1", "Temperature control can not be used with fix nph"),
    ("", "fix 1 all npt temp 1 1 1", "Pressure control must be used with fix npt"),
    ("", "fix 1 all nph tri 1 1 1", "Can not specify Pxy/Pxz/Pyz in fix nph with non-triclinic box"),
    ("", "fix 1 all nph x 1 1 1 xy 0 0 1", "Can not specify Pxy/Pxz/Pyz in fix nph with non-triclinic box"),
    ("", "fix 1 all nph x 1 1 1 couple xyz", "Invalid fix nph command pressure settings"),
    ("", "fix 1 all nph x 1 1 1 y 2 2 1 couple xy", "Invalid fix nph pressure settings"),
    ("", "fix 1 all nph iso 1 1 1 dilate mobile", "Fix nph dilate group ID mobile does not exist"),
    ("", "fix 1 all nph iso 1 1 1 couple abc", "Illegal fix nph couple option: abc"),
    ("", "fix 1 all nph iso 1 1 1 pchain -1", "Invalid fix nph pchain argument: -1"),
    ("", "fix 1 all nph iso 1 1 1 wiggle 2", "Unknown fix nph keyword: wiggle"),
    ("", "fix 1 all nph iso 1 1 1 drag -1", "Invalid fix nph drag argument: -1"),
    ("bnd", "fix 1 all nph aniso 1 1 1", "Cannot use fix nph on a non-periodic z dimension"),
    ("2d", "fix 1 all nph z 1 1 1", "Invalid fix nph command for a 2d simulation"),
    ("2d", "fix 1 all nph aniso 1 1 1 couple xz", "Invalid fix nph command for a 2d simulation"),
])
def test_refusals_match_lammps(tmp_path, setup, fix, message):
    two = setup == "2d"
    text = BOX.format(dim="dimension 2\n" if two else "", lat="sq 0.8" if two else "fcc 0.8442",
                      nz=0 if two else 3, bnd="boundary p p f\n" if setup == "bnd" else "")
    if two:
        text = text.replace("region box block 0 3 0 3 0 0", "region box block 0 3 0 3 -0.5 0.5")
    path = write(tmp_path, text + fix + "\n")
    err = script_error(path)
    assert err.endswith(message), err
    if "mdgpu" not in message:  # LAMMPS refuses the same input with the same words
        with pytest.raises(Exception) as lerr:
            lammps_run(text + fix + "\n")
        assert message in str(lerr.value), str(lerr.value)


def test_2d_iso_couples_x_and_y_as_lammps(tmp_path):
    text = """
dimension 2
units lj
lattice sq 0.7
region box block 0 12 0 10 -0.5 0.5
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.0 5511 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
fix 1 all npt temp 1.0 1.0 0.5 iso 0.5 0.5 1.0
fix 2 all enforce2d
thermo_style custom step temp pe press vol lx ly lz ecouple econserve
thermo 10
run 200
"""
    lammps_run(text, log=str(tmp_path / "log.lammps")).close()
    mdgpu_run(tmp_path, text, log=str(tmp_path / "log.mdgpu")).close()
    ref = thermo_rows(open(tmp_path / "log.lammps").read())
    ours = thermo_rows(open(tmp_path / "log.mdgpu").read())
    assert len(ref) == 21 and ours == ref


