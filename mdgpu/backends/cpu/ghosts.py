"""Periodic images ("ghost atoms") within the list cutoff of the box faces.

Ghost g is a copy of local atom ``src[g]`` shifted by ``img[g] * L``. Images are made one
dimension at a time from locals and earlier ghosts, so edges and corners are covered, and
several layers are made when the box is shorter than the cutoff (as LAMMPS does).
Layout: x (n, 3) float64 row-major; src int32; img (nghost, 3) int32. Each dimension is a
parallel count pass, a prefix sum and a parallel fill pass.
"""
import numpy as np
from numba import njit, prange
from numba.extending import register_jitable


@njit(parallel=True, cache=True)
def _count_images(pos, d, lo, hi, L, cut, layers, counts):
    for a in prange(pos.shape[0]):
        p = pos[a, d]
        c = 0
        for k in range(-layers, layers + 1):
            q = p + k * L
            if k != 0 and q >= lo - cut and q <= hi + cut:
                c += 1
        counts[a] = c


@njit(parallel=True, cache=True)
def _fill_images(pos, srcs, imgs, d, lo, hi, L, cut, layers, offsets, pos_out, src_out, img_out):
    for a in prange(pos.shape[0]):
        p = pos[a, d]
        m = offsets[a]
        for k in range(-layers, layers + 1):
            q = p + k * L
            if k != 0 and q >= lo - cut and q <= hi + cut:
                pos_out[m, 0] = pos[a, 0]
                pos_out[m, 1] = pos[a, 1]
                pos_out[m, 2] = pos[a, 2]
                pos_out[m, d] = q
                src_out[m] = srcs[a]
                img_out[m, 0] = imgs[a, 0]
                img_out[m, 1] = imgs[a, 1]
                img_out[m, 2] = imgs[a, 2]
                img_out[m, d] += k
                m += 1


def build_ghosts(x, lo, hi, cut, periodic):
    """Return (src, img) of every image within ``cut`` of the box, dims handled in turn.
    ``cut`` may be per dimension (fractional coordinates of a triclinic box: lo 0, hi 1)."""
    n = len(x)
    L = hi - lo
    cuts = np.broadcast_to(np.asarray(cut, dtype=np.float64), (3,))
    pos = x
    srcs = np.arange(n, dtype=np.int32)
    imgs = np.zeros((n, 3), dtype=np.int32)
    g_src = [np.zeros(0, dtype=np.int32)]
    g_img = [np.zeros((0, 3), dtype=np.int32)]
    g_pos = [np.zeros((0, 3))]
    for d in range(3):
        if not periodic[d]:
            continue
        cut = float(cuts[d])
        layers = int(np.ceil(cut / L[d]))
        cur_pos = np.concatenate([pos] + g_pos) if len(g_pos) > 1 else pos
        cur_src = np.concatenate([srcs] + g_src)
        cur_img = np.concatenate([imgs] + g_img)
        counts = np.empty(len(cur_pos), dtype=np.int64)
        _count_images(cur_pos, d, lo[d], hi[d], L[d], cut, layers, counts)
        offsets = np.zeros(len(cur_pos), dtype=np.int64)
        if len(counts) > 1:
            np.cumsum(counts[:-1], out=offsets[1:])
        total = int(counts.sum())
        p_out = np.empty((total, 3))
        s_out = np.empty(total, dtype=np.int32)
        i_out = np.empty((total, 3), dtype=np.int32)
        _fill_images(cur_pos, cur_src, cur_img, d, lo[d], hi[d], L[d], cut, layers, offsets, p_out, s_out, i_out)
        g_pos.append(p_out)
        g_src.append(s_out)
        g_img.append(i_out)
    return np.concatenate(g_src), np.concatenate(g_img)


# A local atom's row of the kernels' position array, shared by the orthogonal and triclinic
# updates (inlined into their parfor bodies; module-level, so the on-disk cache stays valid).
@register_jitable(inline="always")
def local_row(x, xall, i):
    xall[i, 0] = x[i, 0]
    xall[i, 1] = x[i, 1]
    xall[i, 2] = x[i, 2]


@register_jitable(inline="always")
def local_row32(x, xall32, i, o):
    xall32[i, 0] = np.float32(x[i, 0] - o[0])
    xall32[i, 1] = np.float32(x[i, 1] - o[1])
    xall32[i, 2] = np.float32(x[i, 2] - o[2])


@njit(parallel=True, cache=True)
def update_positions(x, xall, src, img, L):
    """xall[:n] = x; xall[n + g] = x[src[g]] + img[g] * L (every step, before forces)."""
    n = x.shape[0]
    for i in prange(n):
        local_row(x, xall, i)
    for g in prange(src.shape[0]):
        s = src[g]
        xall[n + g, 0] = x[s, 0] + img[g, 0] * L[0]
        xall[n + g, 1] = x[s, 1] + img[g, 1] * L[1]
        xall[n + g, 2] = x[s, 2] + img[g, 2] * L[2]


@njit(parallel=True, cache=True)
def update_positions32(x, xall32, src, img, L, o):
    """single: the kernel's float32 copy of locals and ghosts relative to the origin ``o``
    (the box's lower corner: the float32 spacing then follows the box's size, not its
    offset); ghost = x[src] - o + img * L, formed in float64 and rounded once."""
    n = x.shape[0]
    for i in prange(n):
        local_row32(x, xall32, i, o)
    for g in prange(src.shape[0]):
        s = src[g]
        xall32[n + g, 0] = np.float32((x[s, 0] - o[0]) + img[g, 0] * L[0])
        xall32[n + g, 1] = np.float32((x[s, 1] - o[1]) + img[g, 1] * L[1])
        xall32[n + g, 2] = np.float32((x[s, 2] - o[2]) + img[g, 2] * L[2])


@njit(parallel=True, cache=True)
def update_positions_tri(x, xall, src, img, h):
    """Triclinic box, h = LAMMPS's (lx, ly, lz, yz, xz, xy): ghost = x[src] + shift, the
    shift formed as LAMMPS's comm (ix lx + iy xy + iz xz, iy ly + iz yz, iz lz)."""
    n = x.shape[0]
    for i in prange(n):
        local_row(x, xall, i)
    for g in prange(src.shape[0]):
        s = src[g]
        xall[n + g, 0] = x[s, 0] + (img[g, 0] * h[0] + img[g, 1] * h[5] + img[g, 2] * h[4])
        xall[n + g, 1] = x[s, 1] + (img[g, 1] * h[1] + img[g, 2] * h[3])
        xall[n + g, 2] = x[s, 2] + img[g, 2] * h[2]


@njit(parallel=True, cache=True)
def update_positions_tri32(x, xall32, src, img, h, o):
    """single precision of :func:`update_positions_tri`, relative to the origin ``o`` as
    :func:`update_positions32` (formed in float64, rounded once)."""
    n = x.shape[0]
    for i in prange(n):
        local_row32(x, xall32, i, o)
    for g in prange(src.shape[0]):
        s = src[g]
        xall32[n + g, 0] = np.float32((x[s, 0] - o[0]) + (img[g, 0] * h[0] + img[g, 1] * h[5] + img[g, 2] * h[4]))
        xall32[n + g, 1] = np.float32((x[s, 1] - o[1]) + (img[g, 1] * h[1] + img[g, 2] * h[3]))
        xall32[n + g, 2] = np.float32((x[s, 2] - o[2]) + img[g, 2] * h[2])


def ghost_positions(box, x, xall, src, img, origin=None):
    """Locals and ghosts into ``xall`` for the box's shape: float64 and absolute, or, given
    the single-precision ``origin`` (3,), float32 relative to it."""
    if origin is not None:
        o = np.asarray(origin, dtype=np.float64)
        if box.triclinic:
            update_positions_tri32(x, xall, src, img, box.h, o)
        else:
            update_positions32(x, xall, src, img, box.lengths, o)
    elif box.triclinic:
        update_positions_tri(x, xall, src, img, box.h)
    else:
        update_positions(x, xall, src, img, box.lengths)
