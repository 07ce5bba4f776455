"""The flat walls' faces (xlo xhi ylo yhi zlo zhi) shared by fix wall/lj93, wall/lj126,
wall/lj1043, wall/harmonic and wall/reflect: the face of a word, refusing one given twice,
and the walls' coordinates when the fix is defined."""
from __future__ import annotations

from ..errors import MdgpuError

FACES = ("xlo", "xhi", "ylo", "yhi", "zlo", "zhi")


def new_face(word, walls, command):
    """Index (0-5) of face ``word``; LAMMPS's refusal when ``walls`` (tuples whose first
    entry is the face) already has it. ``command``: 'fix wall' or 'fix wall/reflect'."""
    face = FACES.index(word)
    if any(w[0] == face for w in walls):
        raise MdgpuError(f"Wall defined twice in {command} command")
    return face


def wall_coords(box, walls, spacing, lattice_units):
    """The walls' coordinates (distance units): EDGE (None) is the box face now, a number is
    scaled by the lattice spacing with ``units lattice``. ``walls``: (face, value, ...)."""
    coords = []
    for face, value, *_ in walls:
        dim, hi = divmod(face, 2)
        if value is None:
            coords.append(float(box.hi[dim] if hi else box.lo[dim]))
        else:
            coords.append(value * float(spacing[dim]) if lattice_units else value)
    return coords
