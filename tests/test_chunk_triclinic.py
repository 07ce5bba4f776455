"""compute chunk/atom bin/1d, bin/2d, bin/3d in a triclinic box (LAMMPS bins in reduced (lamda)
coordinates and requires ``units reduced`` there) against LAMMPS (the lammps module, same
process): the fix ave/chunk files and the printed thermo rows equal LAMMPS's, a 2-D sheared box
under fix deform + nvt/sllod (as examples/VISCOSITY/in.nemd.2d) and a 3-D tilted box; LAMMPS's
refusal of box / lattice units as the same one-line error."""
import pytest

from conftest import script_error, write
from test_averages import _run_both

NEMD2D = """
units lj
dimension 2
atom_style atomic
neigh_modify delay 0 every 1
lattice sq2 0.6
region simbox prism 0 8 0 8 -0.1 0.1 0.5 0.0 0.0
create_box 1 simbox
create_atoms 1 box
pair_style lj/cut 2.5
pair_coeff * * 1 1
mass * 1.0
velocity all create 1.0 97287
fix 3 all enforce2d
fix 1 all nvt/sllod temp 1.0 1.0 0.1
fix 2 all deform 1 xy erate 0.2 remap v
compute layers all chunk/atom bin/1d y center 0.125 units reduced
fix 4 all ave/chunk 5 4 20 layers vx density/number file profile.txt
compute tilt all temp/deform
thermo 20
thermo_style custom step temp press pxy
thermo_modify temp tilt
run 60
"""
TRI3D = """
units lj
atom_style atomic
lattice fcc 0.8442
region box prism 0 4 0 4 0 4 1.0 0.5 -0.7
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.5 4928 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0
fix 1 all nve
compute c2 all chunk/atom bin/2d x lower 0.25 z 0.1 0.3 units reduced
compute c3 all chunk/atom bin/3d x lower 0.5 y center 0.5 z upper 0.5 units reduced
compute t2 all temp/chunk c2 temp
fix 2 all ave/chunk 10 2 20 c2 vx vy temp file c2.txt
fix 3 all ave/chunk 10 1 10 c3 density/mass vz file c3.txt
fix 5 all ave/time 20 1 20 c_t2 mode vector file t2.txt
thermo 20
run 40
"""


@pytest.mark.parametrize("text,files", [(NEMD2D, ("profile.txt",)), (TRI3D, ("c2.txt", "c3.txt", "t2.txt"))])
def test_triclinic_chunks_equal_lammps(tmp_path, monkeypatch, text, files):
    ref, ours = _run_both(tmp_path, monkeypatch, text)
    assert len(ref) >= 3 and ours == ref
    for name in files:
        lmp = (tmp_path / "lammps" / name).read_text()
        assert lmp.count("\n") > 6, name
        assert (tmp_path / "mdgpu" / name).read_text() == lmp, name


@pytest.mark.parametrize("units", ["box", "lattice"])
def test_triclinic_bins_need_reduced_units(tmp_path, units):
    text = TRI3D.split("compute c2")[0] + f"compute c all chunk/atom bin/1d x lower 0.5 units {units}\n"
    assert script_error(write(tmp_path, text)).endswith(
        "compute: Compute chunk/atom for triclinic boxes requires units reduced")
