"""The simulator patch of tests/sim_fast.py: shared-array allocation is atomic.

A dict whose lookup sleeps forces the thread switch that, under load, fell between numba-cuda's
lookup and store (the nondeterministic cuda_sim_cudatri npt_shrink failure): two threads of one
block asking for the same shared array must get the same array.
"""
import threading
import time

import numpy as np

import sim_fast


class _SlowLookup(dict):
    def get(self, key, default=None):
        hit = super().get(key, default)
        time.sleep(0.02)  # the other thread runs its lookup inside this window
        return hit


def _two_threads(alloc_fn):
    from numba.cuda.simulator.kernelapi import FakeCUDAShared

    shared = FakeCUDAShared(0)
    shared._allocations = _SlowLookup()
    got = [None, None]

    def kernel_line(k):
        got[k] = alloc_fn(shared, 8, np.int32)  # one source line, as in a kernel

    threads = [threading.Thread(target=kernel_line, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return got


def test_stock_allocation_splits_under_a_thread_switch():
    # the schedule below does reproduce the race: without the lock each thread gets its own array
    sim_fast.install_shared_lock()
    from numba.cuda.simulator.kernelapi import FakeCUDAShared

    a, b = _two_threads(FakeCUDAShared.stock_array)
    assert a is not b


def test_locked_allocation_is_one_array_per_line():
    sim_fast.install_shared_lock()
    from numba.cuda.simulator.kernelapi import FakeCUDAShared

    a, b = _two_threads(FakeCUDAShared.array)
    assert a is b
    assert a.shape == (8,) and a.dtype == np.int32
