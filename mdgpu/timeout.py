"""LAMMPS's Timer timeout: a wall-clock limit (``timer timeout``) checked before a run's steps
every ``every`` steps, which fix halt (error soft|continue) also trips. Once expired the run
stops before its next step, and later runs are skipped (LAMMPS's is_timeout) until a fix halt
with ``error continue`` restores the limit after its run (reset)."""
from __future__ import annotations

import time


class Timeout:
    def __init__(self):
        self.limit = -1.0   # seconds; < 0 off, 0 expired
        self.saved = -1.0   # the limit at the run's start (reset restores it)
        self.every = 10
        self.start = time.perf_counter()
        self._next = -1

    def set(self, limit=None, every=None):
        """The ``timer`` command: the window opens now."""
        if limit is not None:
            self.limit = float(limit)
        if every is not None:
            self.every = int(every)
        self.start = time.perf_counter()

    def expired(self) -> bool:
        return self.limit == 0.0

    def force(self):
        self.limit = 0.0

    def reset(self):
        self.limit = self.saved

    def init_run(self):
        self.saved = self.limit
        self._next = -1 if self.limit < 0 else self.every

    def steps_to_check(self, i) -> int:
        """Steps a compiled segment may take from step index i before the next check."""
        if self._next < 0 or self.limit == 0.0:
            return 1 << 62
        return max(self._next - i, 0)

    def check(self, i, warn) -> bool:
        """True when the run must stop before its step i (0-based); ``warn(text)`` prints
        LAMMPS's warning when the wall-clock limit is what stopped it. A caller that skips
        step indices (compiled segments) is checked at the first index past a check."""
        if self.limit == 0.0:
            return True
        if self._next < 0 or i < self._next:
            return False
        if time.perf_counter() - self.start < self.limit:
            while self._next <= i:
                self._next += self.every
            return False
        warn("Wall time limit reached")
        self.limit = 0.0
        return True
