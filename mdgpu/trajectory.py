"""Frames kept in memory during a run (``sim.keep(every=N)``): a writer like a dump.

Each frame holds positions in atom-id order - wrapped and unwrapped (x + image L) - the box
lengths, the step and the time (lj units: distance sigma, time tau).
"""
from __future__ import annotations

import numpy as np


class FrameRecorder:
    id = "__keep__"
    style = "memory"

    def __init__(self, every: int, dt: float, clock=None):
        if every <= 0:
            raise ValueError("keep every must be a positive number of steps")
        self.every = every
        self.dt = dt
        # The simulation's time at each frame (follows timestep changes); None: step * dt.
        self._clock = clock
        self._times: list[float] = []
        self.steps: list[int] = []
        self.wrapped: list[np.ndarray] = []
        self.unwrapped: list[np.ndarray] = []
        self.boxes: list[np.ndarray] = []
        self.types = None
        self.masses = None

    def due(self, step: int) -> bool:
        return step % self.every == 0 and (not self.steps or self.steps[-1] != step)

    def write(self, state, step: int) -> None:
        order = np.argsort(state.ids, kind="stable")
        self.steps.append(step)
        self._times.append(self._clock() if self._clock is not None else step * self.dt)
        self.wrapped.append(state.wrapped()[0][order])
        self.unwrapped.append(state.unwrapped()[order])
        self.boxes.append(state.box.lengths.copy())
        if self.types is None:
            self.types = state.types[order].copy()
            self.masses = state.per_atom_mass()[order].copy()

    @property
    def times(self) -> np.ndarray:
        return np.asarray(self._times, dtype=float)

    def close(self):
        pass
