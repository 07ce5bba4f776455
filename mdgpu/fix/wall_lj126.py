"""``fix ID GROUP wall/lj126 face coord epsilon sigma cutoff ...``: flat walls with LAMMPS's
wall/lj126 interaction (mdgpu.wallmath.LJ126); arguments, keywords and output as fix/_wall.py."""
from __future__ import annotations

from ..styles import fix_style
from ..wallmath import LJ126
from ._wall import FixWallBase


@fix_style("wall/lj126")
class FixWallLJ126(FixWallBase):
    wall_style = LJ126
