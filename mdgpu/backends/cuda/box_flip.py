"""LAMMPS's box flip on the device (fix deform / fix npt pre_exchange, Backend.box_flip): the
image flags follow the flip (Domain::image_flip) and every atom is remapped into the flipped
box through lamda coordinates (Domain::remap), as the host's box_change.flip_host does.

Layout: x (3, N) storage dtype in the device frame, image (3, N) int32; lo, h, hinv (3,),
(6,), (6,) storage dtype: the flipped box, already on the device (box_assign_tri). One thread
per atom; arithmetic in the storage precision, in State._wrapped_triclinic's order (lamda, one
period per periodic dimension, then as many as needed, MAX with 0, back to x) so double
precision rounds as the cpu backend does. Velocities are untouched (remap, not pbc).
"""
import math

from numba import cuda

_FLIP = {}


def make_flip_kernels(prec):
    """The flip kernel of one precision mode (a stable function per mode: the jit cache keys on it)."""
    if prec.mode in _FLIP:
        return _FLIP[prec.mode]
    S = prec.store
    ZERO, ONE = S(0.0), S(1.0)

    def flip_atoms_tri(x, image, n, m, nf, p, lo, h, hinv, px, py, pz):
        """Edge vectors b' = b + m a, c' = c + p b + nf a (m, nf, p = flipxy, flipxz, flipyz):
        images y' = y - p z, then x' = x - m y' - nf z; then the remap into [0, 1)."""
        i = cuda.grid(1)
        if i >= n:
            return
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
            if c < ZERO:
                c += ONE
                img -= 1
            if c >= ONE:
                c -= ONE
                img += 1
            if c < ZERO or c >= ONE:  # more than one period away: LAMMPS's remap loops
                s = math.floor(c)
                c -= S(s)
                img += int(s)
                if c >= ONE:
                    c -= ONE
                    img += 1
            if c < ZERO:
                c = ZERO
            image[d, i] = img
            lam[d] = c
        x[0, i] = h[0] * lam[0] + h[5] * lam[1] + h[4] * lam[2] + lo[0]
        x[1, i] = h[1] * lam[1] + h[3] * lam[2] + lo[1]
        x[2, i] = h[2] * lam[2] + lo[2]

    _FLIP[prec.mode] = {"flip_atoms_tri": flip_atoms_tri}
    return _FLIP[prec.mode]
