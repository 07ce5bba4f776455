"""Shrink-wrapping on the device and the count of atoms beyond fixed faces (mdgpu.domain's
rules, without copying positions to the host).

``shrink_wrap``: ONE block of BLOCK threads; each thread takes a block-stride slice of the
atoms, min/max per dimension go through one shared-memory tree, thread 0 resets lo/hi/L of
the non-periodic dimensions: ``s`` faces at extent -/+ pad, ``m`` faces no closer than their
initial position (LAMMPS's reset_box). One block is enough: it runs at neighbour builds only.
``count_beyond_fixed``: one thread per atom, atomic count into ``ctl[LOST]`` of atoms below
an ``f`` lo face or at/above an ``f`` hi face.
Layout: x (3, N) storage dtype; lo, hi, L, pad, min_lo, min_hi (3,) storage dtype; faces
(6,) int32 codes FACE_CODES per (dimension, side) as faces[2 d + side]. Arithmetic in the
storage precision (float64 in double mode: the host formula bit for bit).
"""
import numpy as np
from numba import cuda, from_dtype

from . import control as C
from .precision import BLOCK

FACE_CODES = {"p": 0, "f": 1, "s": 2, "m": 3}
_CACHE = {}


def face_codes(boundary) -> np.ndarray:
    return np.array([FACE_CODES[s] for pair in boundary for s in pair], dtype=np.int32)


def make_box_kernels(prec):
    if prec.mode in _CACHE:
        return _CACHE[prec.mode]
    S = prec.store
    dt = from_dtype(np.dtype(S))
    BIG = S(1.0e30) if S == np.float32 else S(1.0e300)

    def shrink_wrap(ctl, gate, x, n, lo, hi, L, pad, min_lo, min_hi, faces):
        if ctl[gate] == 0 or n == 0:
            return
        smin = cuda.shared.array((3, BLOCK), dt)
        smax = cuda.shared.array((3, BLOCK), dt)
        t = cuda.threadIdx.x
        for d in range(3):
            a = BIG
            b = -BIG
            for k in range(t, n, BLOCK):
                v = x[d, k]
                a = min(a, v)
                b = max(b, v)
            smin[d, t] = a
            smax[d, t] = b
        h = BLOCK // 2
        while h > 0:
            cuda.syncthreads()
            if t < h:
                for d in range(3):
                    smin[d, t] = min(smin[d, t], smin[d, t + h])
                    smax[d, t] = max(smax[d, t], smax[d, t + h])
            h //= 2
        if t != 0:
            return
        for d in range(3):
            flo = faces[2 * d]
            fhi = faces[2 * d + 1]
            if flo == 0:
                continue
            if flo == 2:
                lo[d] = smin[d, 0] - pad[d]
            elif flo == 3:
                lo[d] = min(smin[d, 0] - pad[d], min_lo[d])
            if fhi == 2:
                hi[d] = smax[d, 0] + pad[d]
            elif fhi == 3:
                hi[d] = max(smax[d, 0] + pad[d], min_hi[d])
            L[d] = hi[d] - lo[d]

    def count_beyond_fixed(ctl, x, n, lo, hi, faces):
        i = cuda.grid(1)
        if i >= n:
            return
        out = False
        for d in range(3):
            if faces[2 * d] == 1 and x[d, i] < lo[d]:
                out = True
            if faces[2 * d + 1] == 1 and x[d, i] >= hi[d]:
                out = True
        if out:
            cuda.atomic.add(ctl, C.LOST, 1)

    _CACHE[prec.mode] = {"shrink_wrap": shrink_wrap, "count_beyond_fixed": count_beyond_fixed}
    return _CACHE[prec.mode]
