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
from . import records as R

from .control import REGRID  # noqa: E402  (sticky: a build found the box too small for the image codes)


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


def box_take(lo, hi, L, size, old, sc, slot):
    """Backend.box_remap on an orthogonal box: the box becomes lo, hi = sc[slot:slot+6] (a
    barostat's box holding another fix's change; the host's lengths lag it); ``old`` as
    box_new leaves it, for dilate_atoms' lamda round trip."""
    if cuda.grid(1) != 0:
        return
    for d in range(3):
        old[d] = float(lo[d])
        old[3 + d] = 1.0 / (float(hi[d]) - float(lo[d]))
        lo_d = sc[slot + d]
        hi_d = sc[slot + 3 + d]
        lo[d] = lo_d
        hi[d] = hi_d
        L[d] = hi_d - lo_d
        size[d] = (hi_d - lo_d) / old[6 + d]


# --- triclinic boxes (fix deform with tilts; see Backend.box_set) -----------------------------
# h, hinv (6,) storage dtype: LAMMPS's h (lx ly lz yz xz xy) and h_inv; ``hold`` (24,) storage
# dtype: the box's 8 corners at the last build (LAMMPS's corners, x fastest). Arithmetic in
# the storage precision, in the host Box's operation order (bit for bit in double).

def box_assign_tri(lo, hi, L, h, hinv, lo0, lo1, lo2, hi0, hi1, hi2, yz, xz, xy, i0, i1, i2, i3, i4, i5):
    """The new box (host float64 values as launch arguments: fix deform's targets, and
    h_inv formed as Box.h_inv does)."""
    if cuda.grid(1) != 0:
        return
    lo[0] = lo0
    lo[1] = lo1
    lo[2] = lo2
    hi[0] = hi0
    hi[1] = hi1
    hi[2] = hi2
    for d in range(3):
        L[d] = hi[d] - lo[d]
        h[d] = L[d]
    h[3] = yz
    h[4] = xz
    h[5] = xy
    hinv[0] = i0
    hinv[1] = i1
    hinv[2] = i2
    hinv[3] = i3
    hinv[4] = i4
    hinv[5] = i5


_TRI = {}


def make_tri_kernels(prec):
    """The precision-dependent triclinic kernels, one set per mode (stable functions: the
    jit cache is keyed by them)."""
    if prec.mode in _TRI:
        return _TRI[prec.mode]
    S = prec.store

    def remap_atoms_tri(x, mask, bit, n, a0, a1, a2, j0, j1, j2, j3, j4, j5, b0, b1, b2, g0, g1, g2, g3, g4, g5):
        """x -> lamda in the old box (lo a, h_inv j) -> x in the new one (lo b, h g): LAMMPS's
        x2lamda / lamda2x for the atoms of group ``bit`` (device frame)."""
        i = cuda.grid(1)
        if i >= n or (mask[i] & bit) == 0:
            return
        d0 = x[0, i] - S(a0)
        d1 = x[1, i] - S(a1)
        d2 = x[2, i] - S(a2)
        l0 = S(j0) * d0 + S(j5) * d1 + S(j4) * d2
        l1 = S(j1) * d1 + S(j3) * d2
        l2 = S(j2) * d2
        x[0, i] = S(g0) * l0 + S(g5) * l1 + S(g4) * l2 + S(b0)
        x[1, i] = S(g1) * l1 + S(g3) * l2 + S(b1)
        x[2, i] = S(g2) * l2 + S(b2)

    def box_moved_tri(ctl, x, n, xhold, lo, h, hold, skin):
        """MOVED = some atom moved more than LAMMPS's trigger for a changing triclinic box:
        the skin less the two largest corner displacements as Neighbor::check_distance
        picks them (backends/box_change.py trigger_sq_tri)."""
        i = cuda.grid(1)
        if i >= n:
            return
        delta1 = 0.0
        delta2 = 0.0
        for k in range(8):
            a = float(k % 2)
            b = float((k // 2) % 2)
            c = float(k // 4)
            c0 = float(h[0]) * a + float(h[5]) * b + float(h[4]) * c + float(lo[0])
            c1 = float(h[1]) * b + float(h[3]) * c + float(lo[1])
            c2 = float(h[2]) * c + float(lo[2])
            u0 = c0 - float(hold[3 * k])
            u1 = c1 - float(hold[3 * k + 1])
            u2 = c2 - float(hold[3 * k + 2])
            delta = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
            if delta > delta1:
                delta1 = delta
            elif delta > delta2:
                delta2 = delta
        delta = 0.5 * (skin - (delta1 + delta2))
        if delta < 0.0:
            delta = 0.0
        r = 0.0
        for d in range(3):
            dd = float(x[d, i]) - float(xhold[d, i])
            r += dd * dd
        if r > delta * delta:
            ctl[C.MOVED] = 1

    def remap_atoms_tri_dev(x, mask, bit, n, old, lo, h):
        """remap_atoms_tri with the boxes on the device: ``old`` (9,) float64 the old lo and
        h_inv (box_remap_tri leaves them), lo and h the new box (a barostat's remap)."""
        i = cuda.grid(1)
        if i >= n or (mask[i] & bit) == 0:
            return
        d0 = x[0, i] - S(old[0])
        d1 = x[1, i] - S(old[1])
        d2 = x[2, i] - S(old[2])
        l0 = S(old[3]) * d0 + S(old[8]) * d1 + S(old[7]) * d2
        l1 = S(old[4]) * d1 + S(old[6]) * d2
        l2 = S(old[5]) * d2
        x[0, i] = h[0] * l0 + h[5] * l1 + h[4] * l2 + lo[0]
        x[1, i] = h[1] * l1 + h[3] * l2 + lo[1]
        x[2, i] = h[2] * l2 + lo[2]

    def group_shear(v, mask, bit, n, sc, slot, dthalf):
        """nh_v_press's off-diagonal step (Backend.group_shear_v): omega_dot = sc[slot:slot+6]
        (Voigt order); vx -= dthalf (vy od_xy + vz od_xz), then vy -= dthalf vz od_yz."""
        i = cuda.grid(1)
        if i >= n or (mask[i] & bit) == 0:
            return
        vx = v[0, i]
        vy = v[1, i]
        vz = v[2, i]
        m = S(-dthalf)
        v[0, i] = vx + m * (vy * S(sc[slot + 5]) + vz * S(sc[slot + 4]))
        v[1, i] = vy + m * vz * S(sc[slot + 3])

    _TRI[prec.mode] = {"remap_atoms_tri": remap_atoms_tri, "box_moved_tri": box_moved_tri,
                       "remap_atoms_tri_dev": remap_atoms_tri_dev, "group_shear": group_shear}
    return _TRI[prec.mode]


def update_shifts_tri(shifts, h, smax, base, ncodes):
    """Image shifts of a triclinic box (grid.DeviceGrid.shift_table's formula) from the current h."""
    c = cuda.grid(1)
    if c >= ncodes:
        return
    f0 = float(c % base - smax)
    f1 = float((c // base) % base - smax)
    f2 = float(c // (base * base) - smax)
    shifts[0, c] = f0 * float(h[0]) + f1 * float(h[5]) + f2 * float(h[4])
    shifts[1, c] = f1 * float(h[1]) + f2 * float(h[3])
    shifts[2, c] = f2 * float(h[2])


def save_corners(ctl, gate, lo, h, hold):
    """hold = the box's 8 corners (lamda (0|1)^3 through lamda2x, x fastest) at a build."""
    if ctl[gate] == 0 or cuda.grid(1) != 0:
        return
    for k in range(8):
        a = float(k % 2)
        b = float((k // 2) % 2)
        c = float(k // 4)
        hold[3 * k] = float(h[0]) * a + float(h[5]) * b + float(h[4]) * c + float(lo[0])
        hold[3 * k + 1] = float(h[1]) * b + float(h[3]) * c + float(lo[1])
        hold[3 * k + 2] = float(h[2]) * c + float(lo[2])


def box_remap_tri(lo, hi, L, h, hinv, old, sc, slot):
    """Backend.box_remap on the device: the box becomes lo, hi, (yz, xz, xy) = sc[slot:slot+9]
    (a barostat's scalars); ``old`` keeps the old lo and h_inv for the atoms' lamda round
    trip; h_inv as Box.h_inv forms it. The cell grid follows at the next build (regrid.py)."""
    if cuda.grid(1) != 0:
        return
    for d in range(3):
        old[d] = float(lo[d])
    for k in range(6):
        old[3 + k] = float(hinv[k])
    for d in range(3):
        lo[d] = sc[slot + d]
        hi[d] = sc[slot + 3 + d]
        L[d] = hi[d] - lo[d]
        h[d] = L[d]
    h[3] = sc[slot + 6]
    h[4] = sc[slot + 7]
    h[5] = sc[slot + 8]
    g0 = float(h[0])
    g1 = float(h[1])
    g2 = float(h[2])
    g3 = float(h[3])
    g4 = float(h[4])
    g5 = float(h[5])
    hinv[0] = 1.0 / g0
    hinv[1] = 1.0 / g1
    hinv[2] = 1.0 / g2
    hinv[3] = -g3 / (g1 * g2)
    hinv[4] = (g3 * g5 - g1 * g4) / (g0 * g1 * g2)
    hinv[5] = -g5 / (g0 * g1)


def stencil_reach(ctl, gate, geom, size, hinv, tri, cut):
    """The cells force path's evaluation between builds of a changing box: the cell stencil's
    reach per periodic dimension from the box as it is now (geometry record slots RX RY RZ;
    the cells of the last build stay: regrid.py re-grids at builds), so a box that shrank
    since the build gets a wider stencil. ``cut``: the
    list cutoff times grid.SAFETY; ``size`` the cell sizes (orthogonal; box_new keeps them),
    ``hinv`` the box's h_inv (triclinic: cells of 1 / nc in lamda, the cutoff's lamda reach
    as Box.lamda_cutoff). REGRID when a reach needs more image shifts than the codes hold."""
    if ctl[gate] == 0 or cuda.grid(1) != 0:
        return
    smax = geom[R.SMAX]
    for d in range(3):
        if geom[R.PX + d] == 0:
            continue
        n = geom[R.NCX + d]
        if tri != 0:
            i0 = float(hinv[0])
            i1 = float(hinv[1])
            i2 = float(hinv[2])
            i3 = float(hinv[3])
            i4 = float(hinv[4])
            i5 = float(hinv[5])
            if d == 0:
                w = math.sqrt(i0 * i0 + i5 * i5 + i4 * i4)
            elif d == 1:
                w = math.sqrt(i1 * i1 + i3 * i3)
            else:
                w = abs(i2)
            r = int(math.ceil(cut * w * float(n)))
        else:
            r = int(math.ceil(cut / float(size[d])))
        if r < 1:
            r = 1
        lo_s = -((-r) // n)
        hi_s = (n - 1 + r) // n
        if lo_s > smax or hi_s > smax:
            ctl[REGRID] = 1
            continue
        geom[R.RX + d] = r
