"""A cheaper block runner for numba-cuda's CUDA simulator, for the test suite only.

Why: the stock simulator starts one Python thread per CUDA thread and its block manager polls
them in a busy loop, so on a 2-core CI machine most of a simulator case's CPU time goes to
thread start-up and to that polling, not to the kernel's Python. Under the GIL the stock
threads already run one after another (a thread body is far shorter than the 5 ms switch
interval), so running them in sequence changes no schedule the tests can see.

What it does, per block:
- a kernel whose code (and every device function it can reach through globals, closures or
  module attributes) names no barrier runs its threads one after another in the calling
  thread, with ``cuda.threadIdx`` / ``blockIdx`` answered from the current loop point;
- a kernel with a barrier (``syncthreads*``, grid sync, warp intrinsics) keeps one thread per
  CUDA thread, but the barrier is a condition variable and the manager joins instead of
  polling.

``MDGPU_SIM_STOCK=1`` leaves the stock block runner in place (to rerun a case under it).

Either way ``install`` makes the simulator's shared-array allocation atomic. numba-cuda's
``FakeCUDAShared.array`` looks its array up by the caller's line and allocates it on a miss
without a lock, so two threads of one block that both miss (a thread switch between the
lookup and the store) get different arrays, and some of the block reads ``np.empty`` garbage.
That was the nondeterministic cuda_sim_cudatri npt_shrink failure: the cell-count scan's
shared tile split in two (an int32 overflow warning in the up-sweep, then wrong cell starts).
tests/test_sim_fast.py forces frequent thread switches to show the race and its cure.
"""
from __future__ import annotations

import os
import sys
import threading
import types

import numpy as np

BARRIER_NAMES = frozenset({"syncthreads", "syncthreads_count", "syncthreads_and", "syncthreads_or",
                           "syncwarp", "this_grid", "sync", "shfl_sync", "shfl_up_sync", "shfl_down_sync",
                           "shfl_xor_sync", "all_sync", "any_sync", "eq_sync", "ballot_sync",
                           "match_any_sync", "match_all_sync", "activemask", "lanemask_lt"})

_current = None  # the loop point of the sequential runner, or None in real threads
_scan_cache: dict = {}


def _code_names(code) -> set:
    names = set(code.co_names)
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            names |= _code_names(const)
    return names


def _may_barrier(fn, seen: set) -> bool:
    """True when ``fn`` or anything it can call may name a barrier (unknown = True)."""
    from numba.cuda.simulator.kernel import FakeCUDAKernel

    fn = getattr(fn, "py_func", fn)
    if isinstance(fn, FakeCUDAKernel):
        fn = fn.fn
    if not isinstance(fn, types.FunctionType):
        return False  # builtins, numpy ufuncs, classes: no barrier inside
    if id(fn) in seen:
        return False
    seen.add(id(fn))
    names = _code_names(fn.__code__)
    if names & BARRIER_NAMES:
        return True
    callees = []
    glb = fn.__globals__
    for name in names:
        obj = glb.get(name)
        if isinstance(obj, types.ModuleType):
            if obj.__name__.split(".")[0] in ("math", "numpy", "numba", "operator"):
                continue
            callees.extend(getattr(obj, n) for n in names if hasattr(obj, n))
        elif obj is not None:
            callees.append(obj)
    for cell in fn.__closure__ or ():
        try:
            callees.append(cell.cell_contents)
        except ValueError:
            pass
    for obj in callees:
        if isinstance(obj, (tuple, list)):
            if any(_may_barrier(o, seen) for o in obj):
                return True
        elif _may_barrier(obj, seen):
            return True
    return False


def barrier_free(fn) -> bool:
    key = id(fn)
    hit = _scan_cache.get(key)
    if hit is None or hit[0] is not fn:
        hit = (fn, not _may_barrier(fn, set()))
        _scan_cache[key] = hit
    return hit[1]


class _LoopPoint:
    """Stands in for the simulator's BlockThread while threads run in sequence."""

    __slots__ = ("blockIdx", "threadIdx", "thread_id")

    def syncthreads(self):
        raise RuntimeError("sim_fast: a barrier in a kernel scanned as barrier-free")

    syncthreads_count = syncthreads_and = syncthreads_or = syncthreads


class _ThreadingShim:
    """``threading`` as kernelapi sees it: current_thread() answers the sequential loop point."""

    def __getattr__(self, name):
        return getattr(threading, name)

    @staticmethod
    def current_thread():
        return _current if _current is not None else threading.current_thread()


def install_shared_lock() -> None:
    """One lock around the simulator's lookup-or-allocate of a static shared array, keyed by
    the calling kernel line as the simulator keys it (one allocation per line per launch)."""
    from numba.cuda.simulator import kernelapi

    shared = kernelapi.FakeCUDAShared
    if getattr(shared, "_mdgpu_locked", False):
        return
    stock = shared.array
    lock = threading.Lock()

    def array(self, shape, dtype, alignment=None):
        if alignment is not None or shape == 0:
            return stock(self, shape, dtype, alignment)  # dynamic shared: one buffer, no lookup
        if not isinstance(dtype, np.dtype):
            from numba.np import numpy_support
            from numba.core import types as nbtypes
            dtype = numpy_support.as_dtype(dtype) if isinstance(dtype, nbtypes.Type) else np.dtype(dtype)
        frame = sys._getframe(1)
        key = (frame.f_code.co_filename, frame.f_lineno)
        with lock:
            res = self._allocations.get(key)
            if res is None:
                res = np.empty(shape, dtype)
                self._allocations[key] = res
        return res

    shared.array = array
    shared.stock_array = stock
    shared._mdgpu_locked = True


def install() -> None:
    """Patch the simulator's block manager (call after numba.cuda is imported, simulator on)."""
    install_shared_lock()
    if os.environ.get("MDGPU_SIM_STOCK") == "1":
        return
    from numba.cuda.simulator import kernel as simkernel
    from numba.cuda.simulator import kernelapi
    from numba.cuda.simulator.kernelapi import Dim3

    if getattr(simkernel.BlockManager, "_mdgpu_fast", False):
        return
    kernelapi.threading = _ThreadingShim()

    class BarrierThread(simkernel.BlockThread):
        def run(self):
            try:
                super().run()
            finally:
                self._manager._exit()

        def syncthreads(self):
            m = self._manager
            with m.cond:
                if m.abort:
                    raise RuntimeError("abort flag set on syncthreads call")
                gen = m.gen
                m.waiting += 1
                if m.waiting >= m.live:
                    m.waiting = 0
                    m.gen += 1
                    m.cond.notify_all()
                else:
                    while gen == m.gen and not m.abort:
                        m.cond.wait()
                if m.abort:
                    raise RuntimeError("abort flag set on syncthreads clear")

    def _exit(self):
        with self.cond:
            self.live -= 1
            if self.exception_seen():
                self.abort = True
            if self.waiting and self.waiting >= self.live:
                self.waiting = 0
                self.gen += 1
            self.cond.notify_all()

    def exception_seen(self):
        return any(t.exception for t in self.threads)

    def run(self, grid_point, *args):
        f = self._f
        dims = self._block_dim
        if barrier_free(f):
            global _current
            point = _LoopPoint()
            point.blockIdx = Dim3(*grid_point)
            bx, by, bz = dims
            try:
                for z in range(bz):
                    for y in range(by):
                        for x in range(bx):
                            point.threadIdx = Dim3(x, y, z)
                            point.thread_id = x + bx * (y + by * z)
                            _current = point
                            f(*args)
            finally:
                _current = None
            return
        self.cond = threading.Condition()
        self.gen = self.waiting = 0
        self.abort = False
        self.threads = [BarrierThread(lambda: f(*args), self, grid_point, p, self._debug)
                        for p in np.ndindex(*dims)]
        self.live = len(self.threads)
        for t in self.threads:
            t.start()
        for t in self.threads:
            t.join()
        # the first real failure, not the aborts it caused in the threads waiting at a barrier
        failed = [t.exception for t in self.threads if t.exception]
        failed.sort(key=lambda e: str(e[0]).find("abort flag set") >= 0)
        if failed:
            raise failed[0][0].with_traceback(failed[0][1])

    simkernel.BlockManager.run = run
    simkernel.BlockManager._exit = _exit
    simkernel.BlockManager.exception_seen = exception_seen
    simkernel.BlockManager._mdgpu_fast = True
