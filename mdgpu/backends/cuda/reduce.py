"""Deterministic device sums of per-atom rows (energy, virial, kinetic energy; issue item 9).

``sum_rows`` reduces each row of ``data`` (R, N), R <= MAX_ROWS, over N: every thread first
accumulates a grid-stride slice of every row, then one shared-memory tree (all rows at once,
log2(BLOCK) barriers) leaves ``partial[r, block]``. Launched once with up to REDUCE_BLOCKS
blocks and once more with one block on the partials, the result lands in ``out[r, 0]`` in a
fixed order (no floating-point atomics: the same input gives the same bits). Accumulation in
the accumulator dtype of the mode.

``reduce_program_kernel(program)``: the second, one-block pass of a float64 group sum (the
block partials of integrate.py's ``final_integrate_mvv``) followed, in the same launch, by
the scalar program that reads it (fix nvt's chain half step): sc[slot] = the sum, then
thread 0 runs ``program(sc, a, b)``. Summation order and bits as groups.py's
``group_final`` (grid-stride over the partials, then the tree), so the fused step gives what
group_reduce + scalar_program gave.
"""
import functools

import numpy as np
from numba import cuda, from_dtype

from .block_tree import rows_tree_sum, tree_sum
from .precision import BLOCK

REDUCE_BLOCKS = 64
MAX_ROWS = 7
_CACHE = {}


def make_reduce_kernel(prec):
    if prec.mode in _CACHE:
        return _CACHE[prec.mode]
    A = prec.acc
    ZERO = A(0.0)
    dt = from_dtype(np.dtype(prec.acc))

    def sum_rows(data, nrows, n, partial):
        s = cuda.shared.array((MAX_ROWS, BLOCK), dt)
        t = cuda.threadIdx.x
        stride = cuda.gridDim.x * BLOCK
        for r in range(nrows):
            acc = ZERO
            for k in range(cuda.blockIdx.x * BLOCK + t, n, stride):
                acc += data[r, k]
            s[r, t] = acc
        rows_tree_sum(s, t, nrows)
        if t == 0:
            for r in range(nrows):
                partial[r, cuda.blockIdx.x] = s[r, 0]

    _CACHE[prec.mode] = sum_rows
    return sum_rows


@functools.lru_cache(maxsize=None)
def reduce_program_kernel(program):
    """The one-block kernel ``(partial, nb, sc, slot, a, b)``: float64 sum of partial[0, :nb]
    into sc[slot], then ``program(sc, a, b)`` on thread 0 (a plain function, see
    Backend.scalar_program; its helpers bound by device_calls.with_device_calls)."""
    from numba import float64
    from .device_calls import with_device_calls
    dev = cuda.jit(device=True, inline=True)(with_device_calls(program))

    def reduce_program(partial, nb, sc, slot, a, b):
        sh = cuda.shared.array(BLOCK, float64)
        t = cuda.threadIdx.x
        acc = 0.0
        for k in range(t, nb, BLOCK):
            acc += partial[0, k]
        sh[t] = acc
        tree_sum(sh, t)
        if t == 0:
            sc[slot] = sh[0]
            dev(sc, a, b)
    return reduce_program
