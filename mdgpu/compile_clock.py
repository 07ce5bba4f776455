"""Time spent in numba's compiler (or loading from its cache), so the run's Loop time can leave
it out: a first run on a fresh install would otherwise report the JIT as simulation speed.

Listens to numba's ``numba:compiler_lock`` event (the lock is held while numba compiles, loads
a cache entry or saves one); nested holds count once, by the outermost one.
"""
from __future__ import annotations

import threading
import time

from numba.core import event


class CompileClock(event.Listener):
    """Seconds and count of outermost numba compilations since :meth:`start`."""

    def __init__(self):
        self.seconds = 0.0
        self.count = 0
        self._depth = threading.local()
        self._t0 = {}

    def on_start(self, ev):
        d = getattr(self._depth, "n", 0)
        if d == 0:
            self._t0[threading.get_ident()] = time.perf_counter()
        self._depth.n = d + 1

    def on_end(self, ev):
        d = getattr(self._depth, "n", 1) - 1
        self._depth.n = d
        if d == 0:
            t0 = self._t0.pop(threading.get_ident(), None)
            if t0 is not None:
                self.seconds += time.perf_counter() - t0
                self.count += 1

    def __enter__(self):
        event.register("numba:compiler_lock", self)
        return self

    def __exit__(self, *exc):
        event.unregister("numba:compiler_lock", self)
        return False
