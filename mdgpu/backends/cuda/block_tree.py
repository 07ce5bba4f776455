"""The shared-memory tree that ends the deterministic block sums of integrate.py and reduce.py.

Layout: ``sh`` is a block's shared array, (BLOCK,) or (rows, BLOCK), in the dtype of the sum
(float64 for group sums, the accumulator dtype for sum_rows); thread t has stored its own
value(s) at column t. After the call sh[..., 0] holds the block's sum, in a fixed pairing
order (the same input gives the same bits); thread 0 made the last addition, so it reads the
sum without another barrier (any other thread would need one).
"""
from numba import cuda

from .precision import BLOCK


@cuda.jit(device=True, inline=True)
def tree_sum(sh, t):
    """Halve the live width log2(BLOCK) times: sh[t] += sh[t + h], a barrier before each."""
    h = BLOCK // 2
    while h > 0:
        cuda.syncthreads()
        if t < h:
            sh[t] += sh[t + h]
        h //= 2


@cuda.jit(device=True, inline=True)
def rows_tree_sum(sh, t, nrows):
    """tree_sum of each of the first ``nrows`` rows of sh at once (one barrier a level)."""
    h = BLOCK // 2
    while h > 0:
        cuda.syncthreads()
        if t < h:
            for r in range(nrows):
                sh[r, t] += sh[r, t + h]
        h //= 2
