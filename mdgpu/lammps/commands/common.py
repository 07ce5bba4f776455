"""Shared parsing helpers and the lists of LAMMPS names mdgpu knows but does not model."""
from __future__ import annotations

import math


from ...errors import MdgpuError, NotSupportedError  # noqa: F401
from ...parse import check_args, finite, integer, number, type_bounds, yesno  # noqa: F401

# Commands of LAMMPS that mdgpu knows by name but does not model.
LAMMPS_COMMANDS = set("""
angle_coeff angle_style angle_write atom_modify balance bond_coeff bond_style bond_write change_box
clear comm_modify comm_style compute compute_modify create_bonds delete_atoms delete_bonds dielectric
dihedral_coeff dihedral_style dihedral_write displace_atoms dynamical_matrix fitpod fix_modify group
group2ndx hyper if improper_coeff improper_style include info jump kim kspace_modify kspace_style label
labelmap log message min_modify min_style minimize neb neb_spin next package pair_write partition
plugin prd python quit read_data read_dump read_restart region_modify replicate rerun reset_atoms
restart run_style set shell special_bonds suffix tad temper temper_grem temper_npt third_order timer
uncompute write_coeff write_data write_dump write_restart
""".split())

LAMMPS_FIXES = set("""
nvt npt nph langevin temp/rescale temp/berendsen temp/csvr momentum recenter setforce addforce
aveforce enforce2d wall/lj93 wall/lj126 wall/reflect wall/harmonic spring rigid shake rattle
ave/time ave/chunk ave/atom ave/histo ave/correlate print deform box/relax gld gle nve/limit
nve/noforce viscous efield gravity heat indent msd press/berendsen deposit evaporate pour
""".split())

THERMO_UNSUPPORTED_PREFIX = ("c_", "f_")


# The parsers live in mdgpu.parse (style classes use them too); the old names stay here.
_float, _finite, _int, _yesno = number, finite, integer, yesno
_check_args = check_args
