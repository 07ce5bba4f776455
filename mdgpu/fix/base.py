"""What every fix shares: the hook protocol, the thermostat target ramp, the group temperature
factor. Fixes act on the state only through the backend's group primitives (Backend.group_*),
so on a device backend they run where the atoms are.

Hooks, each optional, in LAMMPS's Verlet order: ``setup`` (after the set-up force),
``initial_integrate``, ``post_force``, ``final_integrate``, ``end_of_step`` (every
``nevery`` steps). ``ecouple`` is the energy a thermostat has exchanged with the system
(energy units); it reads back scalars, so it is called on output steps only.
"""
from __future__ import annotations

from ..errors import MdgpuError


class Fix:
    style = "base"
    time_integrate = False
    nevery = 1
    # Whether econserve (TotEng + ecouple) stays constant up to integration error with this
    # fix: true where the fix tallies the energy it exchanges, false for random kicks and
    # momentum removal, whose exchange LAMMPS does not tally either (no fix langevin tally).
    conserves_energy = True
    #: scalar programs the fix runs (compiled for the device by tests/test_cuda_ptx.py).
    programs = ()
    #: True where LAMMPS applies the fix during minimize (min_setup, min_post_force): its
    #: ``setup`` and ``post_force`` then run at the minimiser's set-up and every evaluation.
    in_minimize = False

    def __init__(self, fix_id: str, group: str = "all", bit: int = 1):
        self.id, self.group, self.bit = fix_id, group, bit

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        """The fix from the words after ``fix ID GROUP STYLE`` (LAMMPS's syntax and defaults)."""
        if args:
            raise MdgpuError(f"fix {cls.style} takes no further arguments")
        return cls(fix_id, group, bit)

    def ecouple(self) -> float:
        return 0.0


def ramp_target(sim, t_start, t_stop):
    """Target at the current step, linear over [beginstep, endstep] of the run."""
    delta = float(sim.step - sim.begin_step)
    if delta != 0.0:
        delta /= sim.end_step - sim.begin_step
    return t_start + delta * (t_stop - t_start)


def half_dtf(sim):
    """LAMMPS's dtf = dt/2 * ftm2v (velocity units per force/mass)."""
    return 0.5 * sim.dt * sim.units.ftm2v


def group_dof(sim, bit):
    """(atoms, dof, tfactor) of a group for compute temp: dof = d n - d, T = tfactor sum m v^2."""
    n = int(sim.state.in_group(bit).sum())
    d = sim.state.box.dimension
    dof = d * n - d
    tfactor = sim.units.mvv2e / (dof * sim.units.boltz) if dof > 0 else 0.0
    return n, dof, tfactor
