"""FixNH::pre_exchange's flip decision for a triclinic barostat: one plain scalar function
called as it is on the host (fix/nh.py) and as an inline device function by the cuda
backend's nh_flip (backends/cuda/box_flip.py), so both decide the same flip, bit for bit.

Everything is float64 (the barostat's box scalars); lengths and tilts in distance units.
"""

DELTAFLIP = 0.1  # LAMMPS's flip hysteresis: a tilt flips past (0.5 + DELTAFLIP) of its length


def flip_tilts(xprd, yprd, yz, xz, xy, px, py):
    """(flipxy, flipxz, flipyz, yz, xz, xy) after FixNH::pre_exchange's test: yz first (its
    flip moves xz by the current xy), then xz and xy; a non-periodic y (``py`` 0) never flips
    yz, a non-periodic x never flips xz or xy; ``>=`` on the upper side as LAMMPS. Flags are
    +1 / -1 (the tilt moved up / down by one length) or 0."""
    xmax = (0.5 + DELTAFLIP) * xprd
    ymax = (0.5 + DELTAFLIP) * yprd
    fxy = 0
    fxz = 0
    fyz = 0
    if py:
        if yz < -ymax:
            yz += yprd
            xz += xy
            fyz = 1
        elif yz >= ymax:
            yz -= yprd
            xz -= xy
            fyz = -1
    if px:
        if xz < -xmax:
            xz += xprd
            fxz = 1
        elif xz >= xmax:
            xz -= xprd
            fxz = -1
        if xy < -xmax:
            xy += xprd
            fxy = 1
        elif xy >= xmax:
            xy -= xprd
            fxy = -1
    return fxy, fxz, fyz, yz, xz, xy
