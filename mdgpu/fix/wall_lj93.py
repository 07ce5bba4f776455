"""``fix ID GROUP wall/lj93 face coord epsilon sigma cutoff ...``: flat walls with LAMMPS's
wall/lj93 interaction (mdgpu.wallmath.LJ93); arguments, keywords and output as fix/_wall.py."""
from __future__ import annotations

from ..styles import fix_style
from ..wallmath import LJ93
from ._wall import FixWallBase


@fix_style("wall/lj93")
class FixWallLJ93(FixWallBase):
    wall_style = LJ93
