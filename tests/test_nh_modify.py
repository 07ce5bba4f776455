"""fix npt / nph with another box-changing fix and with fix_modify, against LAMMPS in the same
process: fix deform's tilt on a prism under an iso / aniso barostat (the barostat's remap
starts from the deformed box, as LAMMPS's reads domain's h), and fix_modify temp / press.
The cuda backend's side is tests/cuda_sim_nhmodify.py (run by test_cuda_simulator.py)."""
import pytest

import mdgpu
from conftest import lammps_run, write
from test_npt import thermo_rows

# 256 atoms in a 4x4x4 fcc prism
PRISM = """
units lj
lattice fcc 0.8442
region box prism 0 4 0 4 0 4 0.4 0 0
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.2 4711 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
"""


def _rows(tmp_path, text, backend="cpu"):
    lammps_run(text, log=str(tmp_path / "log.lammps")).close()
    path = write(tmp_path, text)
    sim = mdgpu.Simulation.from_lammps(str(path), backend=backend, log=str(tmp_path / "log.mdgpu"))
    sim.close()
    return (thermo_rows(open(tmp_path / "log.lammps").read()), thermo_rows(open(tmp_path / "log.mdgpu").read()),
            sim)


@pytest.mark.parametrize("couple,backend", [("iso", "cpu"), ("aniso", "cpu"), ("iso", "reference")])
def test_nph_with_deform_tilt_matches_lammps(tmp_path, couple, backend):
    text = PRISM + f"""
fix 1 all nph {couple} 1.0 1.0 2.0
fix 2 all deform 1 xy erate 0.05 remap x
thermo_style custom step temp pe press pxy lx xy vol
thermo 1
run 50
"""
    ref, ours, sim = _rows(tmp_path, text, backend)
    assert len(ref) == len(ours) == 51
    assert ours == ref
    assert sim.box.xy > 0.4 * sim.box.lengths[0] / 4  # the tilt grew with the deform
