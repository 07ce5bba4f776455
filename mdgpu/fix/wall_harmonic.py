"""``fix ID GROUP wall/harmonic face coord epsilon sigma cutoff ...``: flat walls with LAMMPS's
wall/harmonic interaction (mdgpu.wallmath.HARMONIC); arguments, keywords and output as fix/_wall.py."""
from __future__ import annotations

from ..styles import fix_style
from ..wallmath import HARMONIC
from ._wall import FixWallBase


@fix_style("wall/harmonic")
class FixWallHarmonic(FixWallBase):
    wall_style = HARMONIC
