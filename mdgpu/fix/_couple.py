"""LAMMPS's pressure coupling (the couple keyword of fix npt/nph, fix press/berendsen and fix
box/relax's codes): which diagonal pressure components are averaged before a barostat acts
on them. ``couple_pressure`` is a plain function called from the barostats' scalar programs
(jitted on the host, inlined on the device through their ``device_calls``), so fix nh and
fix press/berendsen couple with the same operations. Pressures in the run's units.
"""
from numba.extending import register_jitable

NONE, XYZ, XY, YZ, XZ = range(5)
COUPLES = {"none": NONE, "xyz": XYZ, "xy": XY, "yz": YZ, "xz": XZ}


def couple_pressure(c, t0, t1, t2):
    """(p_x, p_y, p_z) from the tensor's diagonal t0 t1 t2 under couple code ``c``: the mean of
    the coupled components for each of them, the others as they are."""
    if c == XYZ:
        ave = 1.0 / 3.0 * (t0 + t1 + t2)
        return ave, ave, ave
    if c == XY:
        ave = 0.5 * (t0 + t1)
        return ave, ave, t2
    if c == YZ:
        ave = 0.5 * (t1 + t2)
        return t0, ave, ave
    if c == XZ:
        ave = 0.5 * (t0 + t2)
        return ave, t1, ave
    return t0, t1, t2


register_jitable(couple_pressure)
