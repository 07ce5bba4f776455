"""Step primitives for fixes inside a compiled run segment (segments.py): the group reductions,
scalings and force terms the fixes' Python paths ask of HostGroupOps, written so that each
gives the same bits as its numpy form.

numpy's float64 ``sum()`` of a contiguous array is a pairwise sum (blocks of 8 accumulators
up to 128 elements, halves above: numpy's pairwise_sum); an ``axis=1`` sum of 3 columns is
left to right; an ``axis=0`` sum of an (n, 3) array is row by row. Those are reproduced
here (checked against numpy in tests/test_segments.py), so a segment's thermostat sees the
per-step path's numbers.

Layout: v, f (n, 3) float64 C order, types/mask int32, mass (ntypes + 1) float64; ``heap``
float64 and ``iheap`` int64 are the fixes' backend values, concatenated by the segment
runner (offsets in the op table). All plain functions made jit-callable (register_jitable).
"""
from __future__ import annotations

import numpy as np
from numba.extending import register_jitable


def _block_sum(a, lo, n):
    """numpy's pairwise_sum for n <= 128: 8 accumulators, then the tail left to right."""
    if n < 8:
        res = 0.0
        for i in range(lo, lo + n):
            res += a[i]
        return res
    r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
    r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
    i = 8
    m = n - n % 8
    while i < m:
        r0 += a[lo + i]
        r1 += a[lo + i + 1]
        r2 += a[lo + i + 2]
        r3 += a[lo + i + 3]
        r4 += a[lo + i + 4]
        r5 += a[lo + i + 5]
        r6 += a[lo + i + 6]
        r7 += a[lo + i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


def pairwise_sum(a, lo, n):
    """numpy's pairwise float64 sum of a[lo:lo + n] (same association, same bits): above 128
    elements the two halves (the first a multiple of 8 long) are summed and added. Written
    with an explicit stack of pending (lo, n, partial) frames instead of recursion."""
    if n <= 128:
        return _block_sum(a, lo, n)
    # frames: (lo, n, state, left sum); state 0 = left half pending, 1 = right half pending
    los = np.empty(64, dtype=np.int64)
    ns = np.empty(64, dtype=np.int64)
    sts = np.zeros(64, dtype=np.int64)
    lefts = np.zeros(64)
    top = 0
    los[0] = lo
    ns[0] = n
    sts[0] = 0
    result = 0.0
    while top >= 0:
        fl, fn = los[top], ns[top]
        n2 = fn // 2
        n2 -= n2 % 8
        if sts[top] == 0:
            sub_lo, sub_n = fl, n2
        else:
            sub_lo, sub_n = fl + n2, fn - n2
        if sub_n <= 128:
            val = _block_sum(a, sub_lo, sub_n)
        else:
            top += 1
            los[top] = sub_lo
            ns[top] = sub_n
            sts[top] = 0
            continue
        # fold val into the frames it completes
        while True:
            if sts[top] == 0:
                lefts[top] = val
                sts[top] = 1
                break
            val = lefts[top] + val
            top -= 1
            if top < 0:
                result = val
                break
    return result


def ramp(step, begin, end, t_start, t_stop):
    """fix/base.ramp_target at ``step`` (temperature units)."""
    delta = float(step - begin)
    if delta != 0.0:
        delta /= end - begin
    return t_start + delta * (t_stop - t_start)


def reduce_mvv(v, types, mass, mask, bit):
    """groupmath.group_sums(..., "mvv"): sum over the group of m v^2 (mass velocity^2)."""
    n = v.shape[0]
    tmp = np.empty(n)
    m = 0
    for i in range(n):
        if mask[i] & bit:
            tmp[m] = mass[types[i]] * ((v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1]) + v[i, 2] * v[i, 2])
            m += 1
    return pairwise_sum(tmp, 0, m)


def scale_v(v, mask, bit, factor):
    """HostGroupOps.group_scale_v: v *= factor for the group's atoms."""
    for i in range(v.shape[0]):
        if mask[i] & bit:
            v[i, 0] *= factor
            v[i, 1] *= factor
            v[i, 2] *= factor


def langevin_forces(v, f, types, order, kslot, rnd, g1, g2, tsqrt, zero):
    """HostGroupOps.group_langevin after the draw: atoms ``order`` (storage indices in
    stream order) get f += g1[t] v + g2[t] tsqrt (rnd[slot] - 0.5); with ``zero`` the mean
    random force over them is taken off again (force units)."""
    cnt = order.shape[0]
    s0 = 0.0
    s1 = 0.0
    s2 = 0.0
    for j in range(cnt):
        i = order[j]
        r = 3 * kslot[j]
        t = types[i]
        a = g1[t]
        b = g2[t] * tsqrt
        fr0 = b * (rnd[r] - 0.5)
        fr1 = b * (rnd[r + 1] - 0.5)
        fr2 = b * (rnd[r + 2] - 0.5)
        f[i, 0] += a * v[i, 0] + fr0
        f[i, 1] += a * v[i, 1] + fr1
        f[i, 2] += a * v[i, 2] + fr2
        if j == 0:
            s0, s1, s2 = fr0, fr1, fr2
        else:
            s0 += fr0
            s1 += fr1
            s2 += fr2
    if zero and cnt > 0:
        m0 = s0 / cnt
        m1 = s1 / cnt
        m2 = s2 / cnt
        for j in range(cnt):
            i = order[j]
            f[i, 0] -= m0
            f[i, 1] -= m1
            f[i, 2] -= m2


for _f in (_block_sum, pairwise_sum, ramp, reduce_mvv, scale_v, langevin_forces):
    register_jitable(_f)
