"""Box change on the device (barostats): the dilation of Backend.box_dilate, the image-shift
table and cell sizes that follow the new lengths, and LAMMPS's shrunken rebuild trigger.

Layout: x (3, N) storage dtype; lo, hi, L, size (3,) storage dtype; ``old`` (9,) float64
scratch: old lo, 1 / old L, then nc per dimension (float64); ``sc`` the fix's float64
scalars; ``hold`` (6,) storage dtype: lo, hi at the last build. ``box_new`` is one thread;
arithmetic in float64 as the host formula (backends/box_change.py), bit for bit in double.
"""
import math

from numba import cuda

from . import control as C

REGRID = 11  # control slot: the box shrank below the cell grid made at attach (sticky)


def box_new(ctl, lo, hi, L, size, old, sc, slot, dx, dy, dz, cut):
    if cuda.grid(1) != 0:
        return
    for d in range(3):
        lo_d = float(lo[d])
        hi_d = float(hi[d])
        old[d] = lo_d
        old[3 + d] = 1.0 / (hi_d - lo_d)
        flag = dx if d == 0 else (dy if d == 1 else dz)
        if flag != 0:
            f = sc[slot + d]
            fp = sc[slot + 3 + d]
            lo_d = (lo_d - fp) * f + fp
            hi_d = (hi_d - fp) * f + fp
        lo[d] = lo_d
        hi[d] = hi_d
        L[d] = hi_d - lo_d
        size[d] = (hi_d - lo_d) / old[6 + d]
        if flag != 0 and size[d] < cut and old[6 + d] > 1.5:
            ctl[REGRID] = 1
        sc[slot + 6 + d] = lo_d
        sc[slot + 9 + d] = hi_d


def dilate_atoms(x, mask, bit, n, old, lo, L):
    i = cuda.grid(1)
    if i >= n or (mask[i] & bit) == 0:
        return
    for d in range(3):
        x[d, i] = L[d] * (old[3 + d] * (x[d, i] - old[d])) + lo[d]


def update_shifts(shifts, L, smax, base, ncodes):
    c = cuda.grid(1)
    if c >= ncodes:
        return
    s0 = c % base - smax
    s1 = (c // base) % base - smax
    s2 = c // (base * base) - smax
    shifts[0, c] = float(s0) * float(L[0])
    shifts[1, c] = float(s1) * float(L[1])
    shifts[2, c] = float(s2) * float(L[2])


def save_box(ctl, gate, lo, hi, hold):
    if ctl[gate] == 0 or cuda.grid(1) != 0:
        return
    for d in range(3):
        hold[d] = lo[d]
        hold[3 + d] = hi[d]


def box_moved(ctl, x, n, xhold, lo, hi, hold, skin):
    """MOVED = some atom moved more than LAMMPS's box-reduced trigger since the last build."""
    i = cuda.grid(1)
    if i >= n:
        return
    a = 0.0
    b = 0.0
    for d in range(3):
        u = float(lo[d]) - float(hold[d])
        w = float(hi[d]) - float(hold[3 + d])
        a += u * u
        b += w * w
    delta = 0.5 * (skin - (math.sqrt(a) + math.sqrt(b)))
    if delta < 0.0:
        delta = 0.0
    r = 0.0
    for d in range(3):
        dd = float(x[d, i]) - float(xhold[d, i])
        r += dd * dd
    if r > delta * delta:
        ctl[C.MOVED] = 1


def virial_copy(sums, sc, slot):
    k = cuda.grid(1)
    if k < 6:
        sc[slot + k] = sums[1 + k, 0]




def box_assign(ctl, lo, hi, L, size, old, lo0, lo1, lo2, hi0, hi1, hi2, cut):
    """Backend.box_set on an orthogonal box (fix deform): the new bounds are given (host
    float64 values as launch arguments, no transfer); ``old`` as box_new leaves it, for
    dilate_atoms' lamda round trip."""
    if cuda.grid(1) != 0:
        return
    for d in range(3):
        lo_d = lo0 if d == 0 else (lo1 if d == 1 else lo2)
        hi_d = hi0 if d == 0 else (hi1 if d == 1 else hi2)
        old[d] = float(lo[d])
        old[3 + d] = 1.0 / (float(hi[d]) - float(lo[d]))
        lo[d] = lo_d
        hi[d] = hi_d
        L[d] = hi_d - lo_d
        size[d] = (hi_d - lo_d) / old[6 + d]
        if size[d] < cut and old[6 + d] > 1.5:
            ctl[REGRID] = 1
