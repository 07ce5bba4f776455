"""Pair forces from the half list, one driver per loop shape, made for a style's evaluator.

``kernels(evaluate, params, precision, ev)`` returns the two loop drivers for one pair style
(HOOMD's PotentialPair<evaluator> idea): the style supplies ``evaluate(rsq, p, one) ->
(f/r, energy)`` and ``params(coeff, ti, tj) -> p``; the drivers own the cutoff test, Newton's
third law, energy and virial sums. About a third of list pairs lie in the skin, so the cutoff
test must not be an unpredictable branch: the loops select, except the one-type loop with
energy, written as a branch (see there) that the vectoriser turns into masked lanes (only the
scalar tail of each row, under four pairs, branches, as the pre-seam kernel's did).

Threads: atoms are split into ``nchunk`` ranges of about equal pair count; each range
accumulates into its own force buffer ``fbuf[chunk]`` (nchunk x nlocal x 3), so Newton's
third law needs no atomics; the buffers are summed afterwards. Ghost j adds its reaction to
its owner atom (``nbro``, the list in owner indices). Each chunk also sums its positions and
per-atom force sums into ``acc[c, 7]``, a finiteness probe the run loop checks every step.

Precision (pair dtype P, accumulator dtype A = fbuf's):
- double: P = A = float64 (LAMMPS's numbers digit for digit).
- mixed: positions float64; the separation is formed in float64 and rounded to float32, the
  pair math is float32, per-atom sums and the reaction scatter are float64.
- single: positions (``xall32``, relative to the box's lower corner), pair math and force
  buffers float32.
Energy and virial are summed in float64 in every mode. numba types a Python float literal as
float64, which would promote a float32 expression; so the drivers use only constants bound
as numpy scalars of the right dtype (ONE, ZERO, AZERO) and the evaluator gets ``one``.
``tests/test_precision.py`` checks the float32 IR for double multiplies/divides.
Reassociation is allowed (``FASTMATH``) but not the no-NaN/no-inf assumptions, so a blow-up
still shows as inf/nan to the checks outside.

numba's on-disk cache: each driver is a closure over plain module-level functions (the
evaluator, made jit-callable with register_jitable), numpy scalars and a hash of the
evaluator's source, all of which pickle stably across processes.
"""
import functools
import hashlib
import inspect

import numpy as np
from numba import njit, prange
from numba.extending import register_jitable

FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}

DTYPES = {"double": (np.float64, np.float64), "mixed": (np.float32, np.float64), "single": (np.float32, np.float32)}


# Stores shared by the drivers (no arithmetic, so the drivers' bits do not depend on them):
# module-level plain functions inlined into the parfor bodies, captured stably by the cache.
@register_jitable(inline="always")
def zero_rows(buf, nrows, zero):
    """buf[0:nrows, 0:3] = zero (a chunk's force buffer before its pairs)."""
    for a in range(nrows):
        buf[a, 0] = zero
        buf[a, 1] = zero
        buf[a, 2] = zero


@register_jitable(inline="always")
def store_sums(acc, c, e, v0, v1, v2, v3, v4, v5, chk):
    """Chunk ``c``'s energy, virial xx yy zz xy xz yz and finiteness probe into acc[c]."""
    acc[c, 0] = e
    acc[c, 1] = v0
    acc[c, 2] = v1
    acc[c, 3] = v2
    acc[c, 4] = v3
    acc[c, 5] = v4
    acc[c, 6] = v5
    acc[c, 7] = chk


@register_jitable(inline="always")
def add_row7(buf, a, h0, h1, h2, h3, h4, h5, h6):
    """buf[a, 0:7] += (h0..h6): an atom's share of a pair's energy and virial."""
    buf[a, 0] += h0
    buf[a, 1] += h1
    buf[a, 2] += h2
    buf[a, 3] += h3
    buf[a, 4] += h4
    buf[a, 5] += h5
    buf[a, 6] += h6


def source_tag(*funcs):
    """Hash of the functions' source: part of each driver's cache key, so editing an evaluator
    recompiles its drivers."""
    h = hashlib.sha1()
    for f in funcs:
        h.update(inspect.getsource(f).encode())
    return h.hexdigest()


@functools.lru_cache(None)
def kernels(evaluate, params, precision, ev):
    """(one_type, multi_type) drivers of this evaluator, precision and energy/virial flag.

    one_type(xall, nbro, nlocal, nbr, count, stride, bounds, p, cutsq, fbuf, tmp, acc):
        one atom type; p = params(coeff, 1, 1), cutsq a P scalar, tmp (nchunk, 3, stride) P scratch.
    multi_type(xall, types_all, nbro, nlocal, nbr, count, stride, bounds, coeff, cutsq, fbuf, acc):
        cutsq (T+1, T+1) P. coeff (T+1, T+1, ncoeff) P in both.
    """
    register_jitable(inline="always")(evaluate)
    register_jitable(inline="always")(params)
    P, A = DTYPES[precision]
    ONE, ZERO, AZERO = P(1.0), P(0.0), A(0.0)
    EV = bool(ev)
    TAG = source_tag(evaluate, params)
    # The double path keeps numba's default error model (the kernels LAMMPS's digits were
    # checked with); the float32 paths use numpy's (no zero-division branch in the pair math).
    opts = dict(parallel=True, cache=True, fastmath=FASTMATH, error_model="python" if precision == "double" else "numpy")

    @njit(**opts)
    def one_type(xall, nbro, nlocal, nbr, count, stride, bounds, p, cutsq, fbuf, tmp, acc):
        """Per i: gather the separations into contiguous scratch rows, run the pair math over
        them (a loop LLVM vectorises), then scatter the reactions. ``p``: the pair's
        coefficients, params(coeff, 1, 1), a tuple of P scalars."""
        tag = TAG  # noqa: F841  (in the cache key)
        for c in prange(bounds.shape[0] - 1):
            fb = fbuf[c]
            gx = tmp[c, 0]
            gy = tmp[c, 1]
            gz = tmp[c, 2]
            zero_rows(fb, nlocal, AZERO)
            e = 0.0
            v0 = 0.0
            v1 = 0.0
            v2 = 0.0
            v3 = 0.0
            v4 = 0.0
            v5 = 0.0
            chk = 0.0
            for i in range(bounds[c], bounds[c + 1]):
                xi = xall[i, 0]
                yi = xall[i, 1]
                zi = xall[i, 2]
                base = i * stride
                n = count[i]
                for k in range(n):
                    j = nbr[base + k]
                    gx[k] = xi - xall[j, 0]
                    gy[k] = yi - xall[j, 1]
                    gz[k] = zi - xall[j, 2]
                # Row sums in the pair dtype (one row is ~40 pairs); added to the buffer once per atom.
                fxi = ZERO
                fyi = ZERO
                fzi = ZERO
                for k in range(n):
                    delx = gx[k]
                    dely = gy[k]
                    delz = gz[k]
                    rsq = delx * delx + dely * dely + delz * delz
                    # Each variant keeps the shape of its pre-seam kernel, whose bits
                    # double runs reproduce (tests/test_pair_frozen.py). With energy: a
                    # branch, which LLVM if-converts when it vectorises; a select after an
                    # unconditional evaluate lets fastmath regroup the energy sum
                    # (e + (inside ? ev - offset : 0) instead of inside ? (e - offset) + ev : e)
                    # and the scalar tail's virial products differently. Forces only: a
                    # select, so the scalar tail of a row has no skin-dependent branch.
                    if EV:
                        fpair = ZERO
                        if rsq < cutsq:
                            fp, ep = evaluate(rsq, p, ONE)
                            fpair = fp
                            e += np.float64(ep)
                    else:
                        inside = rsq < cutsq
                        fp, ep = evaluate(rsq, p, ONE)
                        fpair = fp if inside else ZERO
                    if EV:
                        v0 += np.float64(delx * delx * fpair)
                        v1 += np.float64(dely * dely * fpair)
                        v2 += np.float64(delz * delz * fpair)
                        v3 += np.float64(delx * dely * fpair)
                        v4 += np.float64(delx * delz * fpair)
                        v5 += np.float64(dely * delz * fpair)
                    fx = delx * fpair
                    fy = dely * fpair
                    fz = delz * fpair
                    gx[k] = fx
                    gy[k] = fy
                    gz[k] = fz
                    fxi += fx
                    fyi += fy
                    fzi += fz
                for k in range(n):
                    o = nbro[base + k]
                    fb[o, 0] -= gx[k]
                    fb[o, 1] -= gy[k]
                    fb[o, 2] -= gz[k]
                fb[i, 0] += fxi
                fb[i, 1] += fyi
                fb[i, 2] += fzi
                # Finiteness probe (not part of any result): non-finite iff a position or a
                # force sum of this chunk is; the backend reports it every step.
                chk += np.float64(xi + yi + zi) + np.float64(fxi + fyi + fzi)
            store_sums(acc, c, e, v0, v1, v2, v3, v4, v5, chk)

    @njit(**opts)
    def multi_type(xall, types_all, nbro, nlocal, nbr, count, stride, bounds, coeff, cutsq, fbuf, acc):
        """Several types: scalar loop, coefficients per pair from the table."""
        tag = TAG  # noqa: F841  (in the cache key)
        for c in prange(bounds.shape[0] - 1):
            fb = fbuf[c]
            zero_rows(fb, nlocal, AZERO)
            e = 0.0
            v0 = 0.0
            v1 = 0.0
            v2 = 0.0
            v3 = 0.0
            v4 = 0.0
            v5 = 0.0
            chk = 0.0
            for i in range(bounds[c], bounds[c + 1]):
                xi = xall[i, 0]
                yi = xall[i, 1]
                zi = xall[i, 2]
                ti = types_all[i]
                fxi = AZERO
                fyi = AZERO
                fzi = AZERO
                base = i * stride
                for jj in range(base, base + count[i]):
                    j = nbr[jj]
                    delx = P(xi - xall[j, 0])
                    dely = P(yi - xall[j, 1])
                    delz = P(zi - xall[j, 2])
                    rsq = delx * delx + dely * dely + delz * delz
                    tj = types_all[j]
                    inside = rsq < cutsq[ti, tj]
                    fp, ep = evaluate(rsq, params(coeff, ti, tj), ONE)
                    fpair = fp if inside else ZERO
                    fxi += delx * fpair
                    fyi += dely * fpair
                    fzi += delz * fpair
                    o = nbro[jj]
                    fb[o, 0] -= delx * fpair
                    fb[o, 1] -= dely * fpair
                    fb[o, 2] -= delz * fpair
                    if EV:
                        e += np.float64(ep if inside else ZERO)
                    if EV:
                        v0 += np.float64(delx * delx * fpair)
                        v1 += np.float64(dely * dely * fpair)
                        v2 += np.float64(delz * delz * fpair)
                        v3 += np.float64(delx * dely * fpair)
                        v4 += np.float64(delx * delz * fpair)
                        v5 += np.float64(dely * delz * fpair)
                fb[i, 0] += fxi
                fb[i, 1] += fyi
                fb[i, 2] += fzi
                chk += np.float64(xi + yi + zi) + np.float64(fxi + fyi + fzi)
            store_sums(acc, c, e, v0, v1, v2, v3, v4, v5, chk)

    return one_type, multi_type


@functools.lru_cache(None)
def peratom_kernel(evaluate, params, precision):
    """The per-atom tally driver of this evaluator and precision, run after a force driver on
    the steps per-atom energy/virial is demanded (the force drivers stay untouched, so forces
    and sums are the same bits whether or not a step tallies per atom):

    tally(xall, types_all, nbro, nlocal, nbr, count, stride, bounds, coeff, cutsq, ebuf):
        ebuf (nchunk, nlocal, 7) float64: per chunk, per atom, energy then virial xx yy zz xy
        xz yz, half of each pair to each end (a ghost's half to its owner, ``nbro``); the
        caller sums the chunks. Pair math in the precision's pair dtype, as the force drivers.
    """
    register_jitable(inline="always")(evaluate)
    register_jitable(inline="always")(params)
    P, _ = DTYPES[precision]
    ONE = P(1.0)
    TAG = source_tag(evaluate, params)
    opts = dict(parallel=True, cache=True, fastmath=FASTMATH, error_model="python" if precision == "double" else "numpy")

    @njit(**opts)
    def tally(xall, types_all, nbro, nlocal, nbr, count, stride, bounds, coeff, cutsq, ebuf):
        tag = TAG  # noqa: F841  (in the cache key)
        for c in prange(bounds.shape[0] - 1):
            eb = ebuf[c]
            for a in range(nlocal):
                for q in range(7):
                    eb[a, q] = 0.0
            for i in range(bounds[c], bounds[c + 1]):
                xi = xall[i, 0]
                yi = xall[i, 1]
                zi = xall[i, 2]
                ti = types_all[i]
                base = i * stride
                for jj in range(base, base + count[i]):
                    j = nbr[jj]
                    delx = P(xi - xall[j, 0])
                    dely = P(yi - xall[j, 1])
                    delz = P(zi - xall[j, 2])
                    rsq = delx * delx + dely * dely + delz * delz
                    tj = types_all[j]
                    if rsq < cutsq[ti, tj]:
                        fpair, ep = evaluate(rsq, params(coeff, ti, tj), ONE)
                        o = nbro[jj]
                        h0 = 0.5 * np.float64(ep)
                        h1 = 0.5 * np.float64(delx * delx * fpair)
                        h2 = 0.5 * np.float64(dely * dely * fpair)
                        h3 = 0.5 * np.float64(delz * delz * fpair)
                        h4 = 0.5 * np.float64(delx * dely * fpair)
                        h5 = 0.5 * np.float64(delx * delz * fpair)
                        h6 = 0.5 * np.float64(dely * delz * fpair)
                        add_row7(eb, i, h0, h1, h2, h3, h4, h5, h6)
                        add_row7(eb, o, h0, h1, h2, h3, h4, h5, h6)

    return tally


@njit(parallel=True, cache=True)
def reduce_buffers(fbuf, f):
    """Sum the per-thread force buffers into f (float64 sums; double and mixed)."""
    nchunk = fbuf.shape[0]
    for a in prange(f.shape[0]):
        sx = 0.0
        sy = 0.0
        sz = 0.0
        for c in range(nchunk):
            sx += fbuf[c, a, 0]
            sy += fbuf[c, a, 1]
            sz += fbuf[c, a, 2]
        f[a, 0] = sx
        f[a, 1] = sy
        f[a, 2] = sz


@njit(parallel=True, cache=True)
def reduce_buffers32(fbuf, f):
    """single: sum the float32 per-thread buffers in float32 (stored into the float64 f)."""
    nchunk = fbuf.shape[0]
    for a in prange(f.shape[0]):
        sx = fbuf[0, a, 0]
        sy = fbuf[0, a, 1]
        sz = fbuf[0, a, 2]
        for c in range(1, nchunk):
            sx += fbuf[c, a, 0]
            sy += fbuf[c, a, 1]
            sz += fbuf[c, a, 2]
        f[a, 0] = sx
        f[a, 1] = sy
        f[a, 2] = sz


def balanced_bounds(count, nchunk):
    """Split atoms 0..n into nchunk contiguous ranges with about equal neighbour counts."""
    n = len(count)
    csum = np.cumsum(count, dtype=np.int64)
    total = int(csum[-1]) if n else 0
    targets = (np.arange(1, nchunk) * total) // max(nchunk, 1)
    cuts = np.searchsorted(csum, targets, side="right")
    return np.concatenate([[0], np.clip(cuts, 0, n), [n]]).astype(np.int64)
