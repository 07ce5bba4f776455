"""Shared parsing helpers and the lists of LAMMPS names mdgpu knows but does not model."""
from __future__ import annotations

import math


from ...errors import MdgpuError, NotSupportedError  # noqa: F401
from .. import known_names
from ...parse import check_args, finite, integer, number, type_bounds, yesno  # noqa: F401

# Every name of the current LAMMPS manual (known_names.py): a LAMMPS command or style that
# mdgpu does not model is "not supported by mdgpu", anything else "unknown".
LAMMPS_COMMANDS = known_names.COMMANDS
LAMMPS_FIXES = known_names.FIX_STYLES

THERMO_UNSUPPORTED_PREFIX = ("c_", "f_")


# The parsers live in mdgpu.parse (style classes use them too); the old names stay here.
_float, _finite, _int, _yesno = number, finite, integer, yesno
_check_args = check_args
