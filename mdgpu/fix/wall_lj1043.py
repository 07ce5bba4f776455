"""``fix ID GROUP wall/lj1043 face coord epsilon sigma cutoff ...``: flat walls with LAMMPS's
wall/lj1043 interaction (mdgpu.wallmath.LJ1043); arguments, keywords and output as fix/_wall.py."""
from __future__ import annotations

from ..styles import fix_style
from ..wallmath import LJ1043
from ._wall import FixWallBase


@fix_style("wall/lj1043")
class FixWallLJ1043(FixWallBase):
    wall_style = LJ1043
