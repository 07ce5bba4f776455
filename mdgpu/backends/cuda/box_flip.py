"""LAMMPS's box flip on the device (fix deform / fix npt pre_exchange, Backend.box_flip): the
image flags follow the flip (Domain::image_flip) and every atom is remapped into the flipped
box through lamda coordinates (Domain::remap), as the host's box_change.flip_host does.

``nh_flip`` (one thread) makes fix npt/nph's flip decision on the device at a reneighbouring
step, from the barostat's float64 box scalars, because the tilt lives on the device between
host syncs and the host does not know which steps rebuild (the device decides them).

Layout: x (3, N) storage dtype in the device frame, image (3, N) int32; lo, h, hinv (3,),
(6,), (6,) storage dtype: the flipped box, already on the device (box_assign_tri). One thread
per atom; arithmetic in the storage precision, in State._wrapped_triclinic's order (lamda, one
period per periodic dimension, then as many as needed, MAX with 0, back to x) so double
precision rounds as the cpu backend does. Velocities are untouched (remap, not pbc).
"""

from numba import cuda

from ...flipmath import flip_tilts
from .cell_index import lamda_pbc

_FLIP = {}
_flip_tilts = cuda.jit(device=True, inline=True)(flip_tilts)


def nh_flip(ctl, gate, sc, slot, h, hinv, flips, px, py):
    """One thread, on a reneighbouring step (``ctl[gate]``): FixNH::pre_exchange's decision
    on the barostat's box sc[slot:slot+9] (lo, hi, yz xz xy; float64), by the host's own
    function (mdgpu.flipmath.flip_tilts, inlined). A flip writes the new tilts into sc and h,
    h_inv as Box.h_inv forms it, and ``flips`` = (flipxy, flipxz, flipyz) for flip_atoms_dev; no flip leaves ``flips`` 0."""
    if cuda.grid(1) != 0:
        return
    flips[0] = 0
    flips[1] = 0
    flips[2] = 0
    if ctl[gate] == 0:
        return
    fxy, fxz, fyz, yz, xz, xy = _flip_tilts(sc[slot + 3] - sc[slot], sc[slot + 4] - sc[slot + 1],
                                            sc[slot + 6], sc[slot + 7], sc[slot + 8], px, py)
    if fxy == 0 and fxz == 0 and fyz == 0:
        return
    sc[slot + 6] = yz
    sc[slot + 7] = xz
    sc[slot + 8] = xy
    h[3] = yz
    h[4] = xz
    h[5] = xy
    g0 = float(h[0])
    g1 = float(h[1])
    g2 = float(h[2])
    g3 = float(h[3])
    g4 = float(h[4])
    g5 = float(h[5])
    hinv[3] = -g3 / (g1 * g2)
    hinv[4] = (g3 * g5 - g1 * g4) / (g0 * g1 * g2)
    hinv[5] = -g5 / (g0 * g1)
    flips[0] = fxy
    flips[1] = fxz
    flips[2] = fyz


def make_flip_kernels(prec):
    """The flip kernel of one precision mode (a stable function per mode: the jit cache keys on it)."""
    if prec.mode in _FLIP:
        return _FLIP[prec.mode]
    S = prec.store
    pbc = lamda_pbc(S)

    @cuda.jit(device=True, inline=True)
    def flip_one(x, image, i, m, nf, p, lo, h, hinv, px, py, pz):
        """Edge vectors b' = b + m a, c' = c + p b + nf a (m, nf, p = flipxy, flipxz, flipyz):
        images y' = y - p z, then x' = x - m y' - nf z; then the remap into [0, 1)."""
        i1 = image[1, i] - p * image[2, i]
        i0 = image[0, i] - (m * i1 + nf * image[2, i])
        image[0, i] = i0
        image[1, i] = i1
        lam = cuda.local.array(3, S)
        d0 = x[0, i] - lo[0]
        d1 = x[1, i] - lo[1]
        d2 = x[2, i] - lo[2]
        lam[0] = hinv[0] * d0 + hinv[5] * d1 + hinv[4] * d2
        lam[1] = hinv[1] * d1 + hinv[3] * d2
        lam[2] = hinv[2] * d2
        for d in range(3):
            periodic = px if d == 0 else (py if d == 1 else pz)
            if periodic == 0:
                continue
            c = lam[d]
            img = image[d, i]
            c, img = pbc(c, img)
            image[d, i] = img
            lam[d] = c
        x[0, i] = h[0] * lam[0] + h[5] * lam[1] + h[4] * lam[2] + lo[0]
        x[1, i] = h[1] * lam[1] + h[3] * lam[2] + lo[1]
        x[2, i] = h[2] * lam[2] + lo[2]

    def flip_atoms_tri(x, image, n, m, nf, p, lo, h, hinv, px, py, pz):
        """fix deform's flip (the host planned it): every atom through flip_one."""
        i = cuda.grid(1)
        if i < n:
            flip_one(x, image, i, m, nf, p, lo, h, hinv, px, py, pz)

    def flip_atoms_dev(ctl, gate, x, image, n, flips, lo, h, hinv, px, py, pz):
        """A barostat's flip, decided on the device (nh_flip wrote ``flips``; all 0: none)."""
        if ctl[gate] == 0:
            return
        i = cuda.grid(1)
        if i >= n or (flips[0] == 0 and flips[1] == 0 and flips[2] == 0):
            return
        flip_one(x, image, i, flips[0], flips[1], flips[2], lo, h, hinv, px, py, pz)

    _FLIP[prec.mode] = {"flip_atoms_tri": flip_atoms_tri, "flip_atoms_dev": flip_atoms_dev}
    return _FLIP[prec.mode]
