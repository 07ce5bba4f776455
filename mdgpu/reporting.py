"""What the run loop tells the outside world: a :class:`Reporter` receives the run's events.

The engine decides *when* output happens (thermo steps); a front end decides *what* is
computed and printed there (the LAMMPS layer's thermo reporter prints LAMMPS's log). The
base reporter is silent and asks for neither energy nor virial, so a bare Simulation
computes forces only.
"""
from __future__ import annotations


class Reporter:
    def needs(self, sim) -> tuple[bool, bool]:
        """(energy, virial) needed on output steps."""
        return False, False

    def run_start(self, sim) -> None:
        """Before the set-up of a run."""

    def row(self, sim, result, header: bool = False) -> None:
        """An output step: ``result`` is the step's ForceResult (energy/virial as asked)."""

    def reads_host_state(self, sim) -> bool:
        """Whether the next row reads the host copy of the per-atom state (a device backend
        copies the whole state before it when true, only its control block and box when false)."""
        return True

    def run_end(self, sim, info: dict) -> None:
        """After the last step: loop time, step count, timers and neighbour statistics."""

    def warning(self, sim, text: str) -> None:
        sim.output.print(f"WARNING: {text}")


class OrderTracker:
    """Order in which per-atom random streams visit atoms (storage indices). The base
    order is by atom id; a front end may emulate another engine's storage order."""

    def order(self, sim):
        import numpy as np
        return np.argsort(sim.state.ids, kind="stable")

    def on_sort(self, sim) -> None:
        """Called before the engine reorders atom storage at a spatial sort."""

    def on_lost(self, sim, lost_ids) -> None:
        """Called before atoms with ``lost_ids`` leave through a non-periodic face."""
