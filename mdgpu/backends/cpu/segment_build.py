"""The neighbour rebuild inside a compiled run segment (segments.py): the displacement blow-up
probe, the wrap into the box, the periodic images, the cell sort and the half list, in the
order and arithmetic of CPUBackend.build_neighbors, so the list (and every force after it)
is the same bits as the Python-driven build's.

It writes into the arrays the Python build keeps (CPUBackend.bufs): the flat buffers are
passed whole and viewed at the sizes of this build, so a list built here is the one the
backend's other methods read afterwards. Where a build cannot finish here it says so before
anything is changed (a large displacement: the Python build raises its error) or after the
wrap (more ghosts, cell atoms or pairs per row than the buffers hold: the Python build
grows them and redoes the build; wrapping an already wrapped state changes nothing).

Layout: x (n, 3) float64 C order, image (n, 3) int32; ghosts gsrc int32 (cap,), gimg int32
(cap, 3); flat buffers 1-D; grid vectors int64 / float64 (3,). Precision: float64 throughout
(the segments run double and mixed only; both keep float64 positions).
"""
from __future__ import annotations

import functools
import math

import numpy as np
from numba.extending import register_jitable

from . import cells, ghosts, neighbors

# build() results besides the new ghost count (>= 0)
UNSAFE = -1    # nothing changed: the Python build decides (and raises the blow-up error)
OVERFLOW = -2  # wrapped already: the Python build grows its buffers and builds


def out_of_box(x, i, lo, L, periodic):
    """Bits of the periodic dimensions where atom ``i`` is out of the box by
    State.wrapped()'s test (floor((x - lo) / L) != 0); the division only below or near the upper face."""
    bits = 0
    for d in range(3):
        if periodic[d]:
            t = x[i, d] - lo[d]
            if (t < 0.0 or t >= 0.999 * L[d]) and math.floor(t / L[d]) != 0.0:
                bits |= 1 << d
    return bits


def wrap_dims(x, image, lo, hi, L, dims):
    """State.wrapped() in place for the dimensions in bits ``dims`` (those where some atom
    is out of the box: out_of_box): shift by floor((x - lo) / L) boxes, then fix a rounding
    to hi or below lo; one pass over the atoms for all of them."""
    if dims == 0:
        return
    n = x.shape[0]
    for i in range(n):
        for d in range(3):
            if not (dims >> d) & 1:
                continue
            s = np.int32(math.floor((x[i, d] - lo[d]) / L[d]))
            x[i, d] -= s * L[d]
            image[i, d] += s
            if x[i, d] >= hi[d]:
                x[i, d] -= L[d]
                image[i, d] += 1
            if x[i, d] < lo[d]:
                x[i, d] += L[d]
                image[i, d] -= 1


def wrap_in_place(x, image, lo, hi, L, periodic):
    """State.wrapped() in place: per periodic dimension, only when some atom is out of the
    box, shift by floor((x - lo) / L) boxes, then fix a rounding to hi or below lo."""
    dims = 0
    for i in range(x.shape[0]):
        dims |= out_of_box(x, i, lo, L, periodic)
    wrap_dims(x, image, lo, hi, L, dims)


def make_images_layers(x, lo, L, cut, layers, periodic, gsrc, gimg):
    """ghosts.build_ghosts serially, in its order (per dimension: locals then earlier
    images, k = -layers..layers), into gsrc/gimg; the ghost count, or -1 past capacity.
    An image made for an earlier dimension has its source's coordinate in this one.
    Any number of layers (a box shorter than the cutoff); make_images is the usual case."""
    n = x.shape[0]
    cap = gsrc.shape[0]
    ng = 0
    for d in range(3):
        if not periodic[d]:
            continue
        lo_c = lo[d] - cut
        hi_c = (lo[d] + L[d]) + cut
        m = n + ng
        for a in range(m):
            src = a if a < n else gsrc[a - n]
            p = x[src, d]
            for k in range(-layers[d], layers[d] + 1):
                q = p + k * L[d]
                if k != 0 and q >= lo_c and q <= hi_c:
                    if ng >= cap:
                        return -1
                    gsrc[ng] = src
                    if a < n:
                        gimg[ng, 0] = 0
                        gimg[ng, 1] = 0
                        gimg[ng, 2] = 0
                    else:
                        gimg[ng, 0] = gimg[a - n, 0]
                        gimg[ng, 1] = gimg[a - n, 1]
                        gimg[ng, 2] = gimg[a - n, 2]
                    gimg[ng, d] += k
                    ng += 1
    return ng


def image_bits(p, lo_d, L_d, cut):
    """Which one-layer images a coordinate ``p`` has in one dimension, as bits (1: k = -1,
    2: k = +1), by make_images_layers's test (p + k L within the cutoff of the box)."""
    lo_c = lo_d - cut
    hi_c = (lo_d + L_d) + cut
    bits = 0
    q = p + (-1) * L_d
    if q >= lo_c and q <= hi_c:
        bits |= 1
    q = p + 1 * L_d
    if q >= lo_c and q <= hi_c:
        bits |= 2
    return bits


def make_images(x, lo, L, cut, layers, periodic, gsrc, gimg, near):
    """make_images_layers's ghosts in its order, for one layer per periodic dimension in one
    pass over the atoms: each atom's images are decided once (image_bits; an image's tests
    in a later dimension are its source's), the atoms with any image listed in ``near``
    (int64, >= n: a * 64 + mask, ascending a), then per dimension only those atoms and the
    earlier images are visited, not every atom again. More layers: make_images_layers."""
    n = x.shape[0]
    for d in range(3):
        if periodic[d] and layers[d] > 1:
            return make_images_layers(x, lo, L, cut, layers, periodic, gsrc, gimg)
    if near.shape[0] < n:
        near = np.empty(n, dtype=np.int64)
    cap = gsrc.shape[0]
    nnear = 0
    for a in range(n):
        mask = 0
        for d in range(3):
            if periodic[d]:
                mask |= image_bits(x[a, d], lo[d], L[d], cut) << (2 * d)
        if mask != 0:
            near[nnear] = a * 64 + mask
            nnear += 1
    ng = 0
    for d in range(3):
        if not periodic[d]:
            continue
        m = ng
        for j in range(nnear):
            bits = (near[j] >> (2 * d)) & 3
            if bits == 0:
                continue
            a = near[j] >> 6
            for b in range(2):
                if bits & (1 << b):
                    if ng >= cap:
                        return -1
                    gsrc[ng] = a
                    gimg[ng, 0] = 0
                    gimg[ng, 1] = 0
                    gimg[ng, 2] = 0
                    gimg[ng, d] = 2 * b - 1
                    ng += 1
        for g in range(m):
            a = gsrc[g]
            bits = image_bits(x[a, d], lo[d], L[d], cut)
            for b in range(2):
                if bits & (1 << b):
                    if ng >= cap:
                        return -1
                    gsrc[ng] = a
                    gimg[ng, 0] = gimg[g, 0]
                    gimg[ng, 1] = gimg[g, 1]
                    gimg[ng, 2] = gimg[g, 2]
                    gimg[ng, d] += 2 * b - 1
                    ng += 1
    return ng


def balanced_bounds_into(count, bounds):
    """pair_kernels.balanced_bounds written into ``bounds`` (nchunk + 1): cut where the
    running pair count first exceeds c * total // nchunk (searchsorted side right)."""
    n = count.shape[0]
    nchunk = bounds.shape[0] - 1
    csum = np.empty(n, dtype=np.int64)
    t = 0
    for i in range(n):
        t += count[i]
        csum[i] = t
    total = t
    bounds[0] = 0
    for c in range(1, nchunk):
        target = (c * total) // nchunk
        lo_i = 0
        hi_i = n
        while lo_i < hi_i:  # first index with csum > target
            mid = (lo_i + hi_i) // 2
            if csum[mid] <= target:
                lo_i = mid + 1
            else:
                hi_i = mid
        bounds[c] = min(max(lo_i, 0), n)
    bounds[nchunk] = n


register_jitable(out_of_box)
register_jitable(wrap_dims)
register_jitable(wrap_in_place)
register_jitable(make_images_layers)
register_jitable(image_bits)
register_jitable(make_images)
register_jitable(balanced_bounds_into)


@functools.lru_cache(None)
def make_build(copy, parallel):
    """The in-segment build for one threading variant; ``copy(dispatcher, parallel=...)``
    is segments._copy (a jit-callable copy of a kernel's Python function).

    build(x, image, types, xhold, limit_sq, box_lo, box_hi, L, periodic, image_periodic, cut,
          layers, gsrc, gimg, xall_f, types_all_f, owner_f, cell_of_f, cell_atoms_f, xs_f, ts_f,
          os_f, rank_f, counts_b, fill_b, g_lo, g_size, g_nc, g_margin, g_dims, ncells, row_lo,
          row_hi, reach_x, cutneighsq, stride, nbr, nbro, count, bounds) -> ghost count | UNSAFE | OVERFLOW
    """
    P = bool(parallel)
    upd = copy(ghosts.update_positions, parallel=P)
    assign = copy(cells.assign_cells, parallel=P)
    csort = copy(cells.counting_sort)
    rsort = copy(cells.row_sort)
    gather = copy(neighbors._gather, parallel=P)
    scan = copy(neighbors._scan, parallel=P)
    scan_rows = copy(neighbors._scan_rows, parallel=P)
    use_sparse = cells.use_sparse

    @register_jitable
    def build(x, image, types, xhold, limit_sq, box_lo, box_hi, L, periodic, image_periodic, cut, layers,
              gsrc, gimg, xall_f, types_all_f, owner_f, cell_of_f, cell_atoms_f, xs_f, ts_f, os_f, rank_f,
              counts_b, fill_b, g_lo, g_size, g_nc, g_margin, g_dims, ncells, row_lo, row_hi, reach_x,
              cutneighsq, stride, nbr, nbro, count, bounds):
        n = x.shape[0]
        # CPUBackend._check_blowup, with a margin: near its limit the Python build decides;
        # the same pass finds the dimensions the wrap has to shift (wrap_in_place's probe)
        out = 0
        for i in range(n):
            dx = x[i, 0] - xhold[i, 0]
            dy = x[i, 1] - xhold[i, 1]
            dz = x[i, 2] - xhold[i, 2]
            d2 = dx * dx + dy * dy + dz * dz
            if not d2 <= 0.81 * limit_sq:
                return UNSAFE
            out |= out_of_box(x, i, box_lo, L, periodic)
        wrap_dims(x, image, box_lo, box_hi, L, out)
        ng = make_images(x, g_lo, L, cut, layers, image_periodic, gsrc, gimg, rank_f)  # rank_f: scratch
        m = n + ng
        if ng < 0 or m > types_all_f.shape[0] or 3 * m > xall_f.shape[0] or m > owner_f.shape[0] \
                or m > cell_of_f.shape[0] or m > cell_atoms_f.shape[0] or m > rank_f.shape[0]:
            return OVERFLOW
        src = gsrc[:ng]
        img = gimg[:ng]
        xall = xall_f[:3 * m].reshape((m, 3))
        upd(x, xall, src, img, L)
        types_all = types_all_f[:m]
        owner = owner_f[:m]
        for i in range(n):
            types_all[i] = types[i]
            owner[i] = i
        for g in range(ng):
            types_all[n + g] = types[src[g]]
            owner[n + g] = src[g]
        cell_of = cell_of_f[:m]
        assign(x, src, img, g_lo, g_size, g_nc, g_margin, g_dims, cell_of)
        # the dense or the sparse index by the rule CPUBackend.build_neighbors applies
        # (cells.sort_cells), so the same branch and the same list as the Python build
        sparse = use_sparse(ncells, m, g_dims[0])
        if sparse:
            cell_start, keys, cell_atoms = rsort(cell_of, g_dims[0], g_dims[1] * g_dims[2], counts_b, fill_b,
                                                 cell_atoms_f[:m])
        else:
            cell_start, cell_atoms = csort(cell_of, ncells, counts_b, fill_b, cell_atoms_f[:m])
            keys = fill_b[:0]
        k = cell_atoms.shape[0]
        if 3 * k > xs_f.shape[0] or k > ts_f.shape[0] or k > os_f.shape[0]:
            return OVERFLOW
        xs = xs_f[:3 * k].reshape((k, 3))
        ts = ts_f[:k]
        os_ = os_f[:k]
        rank = rank_f[:m]
        rank[:] = -1
        gather(xall, types_all, owner, cell_atoms, xs, ts, os_, rank)
        if sparse:
            scan_rows(xs, ts, os_, keys, cell_atoms, cell_start, rank, cell_of, n, row_lo, reach_x, g_dims[0],
                      cutneighsq, stride, nbr, nbro, count)
        else:
            scan(xs, ts, os_, cell_atoms, cell_start, rank, cell_of, n, row_lo, row_hi, reach_x, cutneighsq,
                 stride, nbr, nbro, count)
        for i in range(n):
            if count[i] > stride:
                return OVERFLOW
        balanced_bounds_into(count, bounds)
        for i in range(n):
            xhold[i, 0] = x[i, 0]
            xhold[i, 1] = x[i, 1]
            xhold[i, 2] = x[i, 2]
        return ng

    return build
