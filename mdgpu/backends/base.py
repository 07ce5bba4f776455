"""The interface every backend implements.

A backend owns the numerical kernels and, for device backends, device copies of the state.
The Simulation calls, per step: ``initial_integrate``, maybe ``build_neighbors``,
``compute_forces(energy, virial)``, ``final_integrate``; and ``sync_to_host`` before output.
Energies are pair energies summed over atoms (not normalised); the virial is the 6-vector
(xx, yy, zz, xy, xz, yz) of W = sum_pairs r_ij f_ij, in the unit style of the run.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

PRECISIONS = ("double", "mixed", "single")


@dataclass
class ForceResult:
    energy: float | None
    virial: np.ndarray | None
    # False when a position or force of this evaluation is not finite (checked every step).
    finite: bool = True


class Backend:
    name = "base"

    def __init__(self, precision: str = "double", threads: int | None = None):
        if precision not in PRECISIONS:
            raise ValueError(f"unknown precision {precision!r}; choose from {', '.join(PRECISIONS)}")
        self.precision = precision
        self.threads = threads

    # --- set-up -------------------------------------------------------------------------
    def attach(self, state, tables, skin: float) -> None:
        """Prepare for a run: pair tables (PairTables of the pair style) and neighbour skin (distance)."""
        raise NotImplementedError

    # --- per step -------------------------------------------------------------------------
    def build_neighbors(self, state) -> None:
        """Wrap atoms into the periodic box (updating image flags), then rebuild neighbour
        data. Device backends do both on the device; the host copy is not touched."""
        raise NotImplementedError

    def compute_forces(self, state, energy: bool, virial: bool) -> ForceResult:
        raise NotImplementedError

    def initial_integrate(self, state, dtv: float, dtf: float, bit: int = 1) -> None:
        """Velocity-Verlet first half for atoms whose mask has ``bit`` (1 = group all):
        v += dtf f / m, x += dtv v. ``dtf`` = dt/2 * ftm2v of the unit style (LAMMPS's)."""
        raise NotImplementedError

    def final_integrate(self, state, dtf: float, bit: int = 1) -> None:
        raise NotImplementedError

    def moved_too_far(self, state, half_skin: float) -> bool:
        """True when an atom moved more than ``half_skin`` since the last build."""
        raise NotImplementedError

    def sort_atoms(self, state) -> None:
        """Reorder atom storage for locality (spatial sort); a no-op where it does not help."""

    # --- optional: neighbour decision on the device ------------------------------------------
    #: True when :meth:`neighbor_step` keeps the rebuild decision on the device (no read-back).
    decides_rebuild_on_device = False

    def neighbor_step(self, state, every: int, delay: int, check: bool, half_skin: float):
        """The step's neighbour decision (LAMMPS's every/delay/check, ``ago`` kept by the backend)
        and, when due, the rebuild, in one call after ``initial_integrate``. Returns None when
        the decision stayed on the device; the counts are then read with :meth:`neighbor_stats`
        on output steps. Only backends with ``decides_rebuild_on_device`` implement it."""
        raise NotImplementedError

    def neighbor_stats(self) -> tuple[int, int]:
        """(builds, dangerous builds) since ``attach``, the set-up build included."""
        raise NotImplementedError

    def closest_pair(self, state):
        """(r^2, i, j) of the closest pair within the list cutoff, storage indices; i = -1 if none."""
        raise NotImplementedError

    def sync_to_host(self, state) -> None:
        """Copy device state into the host arrays (no-op for host backends)."""

    def sync_from_host(self, state) -> None:
        """Copy host arrays changed by host-side fixes back to the device (no-op for host
        backends). The Simulation calls it after fixes other than nve touched the state."""

    # --- statistics ---------------------------------------------------------------------
    def neighbor_count(self) -> int:
        return 0

    def ghost_count(self) -> int:
        return 0

    @property
    def nthreads(self) -> int:
        return 1
