"""What every compute shares: what it produces, what it needs from the force evaluation, and
LAMMPS's invocation rule (a compute is evaluated only on the steps something asks for it, and
at most once per step and kind).

A compute is one class in one module of ``mdgpu/compute``, registered with
``@compute_style("NAME")``. The simulation keeps them in ``sim.computes`` ({ID: Compute}, in
definition order). Consumers (thermo, dumps, fix ave/*, variables) call :meth:`Compute.scalar`,
:meth:`Compute.vector` or :meth:`Compute.peratom`; these cache per step, so two consumers on
one step share one evaluation, and call the subclass's ``compute_*``.

Before a step's forces are evaluated the run loop asks every consumer due at that step for its
:class:`Demand` (energy, virial, per-atom energy/virial); a consumer ORs in the ``demand`` of
each compute it will invoke, so pe/atom and stress/atom cost nothing on steps nobody prints.
Computes read the state through the backend's group primitives (``sim.backend.group_*``) where
one exists, so on the cuda backend a reduction stays on the device and only the printed numbers
come back; per-atom results are host arrays in storage order.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..errors import MdgpuError


@dataclass(frozen=True)
class Demand:
    """What one force evaluation must produce besides forces. ``peratom``: per-atom pair
    energy (N) and virial (N x 6, xx yy zz xy xz yz), half of each pair to each atom as
    LAMMPS's eatom/vatom; the backend returns them in ForceResult.eatom / .vatom."""

    energy: bool = False
    virial: bool = False
    peratom: bool = False

    def __or__(self, other: "Demand") -> "Demand":
        return Demand(self.energy or other.energy, self.virial or other.virial,
                      self.peratom or other.peratom)

    def __bool__(self) -> bool:
        return self.energy or self.virial or self.peratom


NOTHING = Demand()


class Compute:
    """Base of every compute style (LAMMPS's Compute): subclasses set the flags and implement
    the ``compute_*`` methods of what they produce."""

    style = "base"
    # What the compute produces (LAMMPS's scalar_flag, vector_flag, peratom_flag, array_flag):
    scalar_flag = False
    vector_flag = False
    peratom_flag = False
    size_vector = 0          # length of the global vector
    size_peratom_cols = 0    # 0: one value per atom; k: an N x k array
    # Extensive results are divided by the atom count in thermo output when norm is yes.
    extscalar = False
    extvector = False
    # A temperature compute can be named by thermo_modify temp / fix_modify ID temp; one with
    # a velocity bias (temp/partial, temp/com, temp/region, ...) removes and restores it.
    tempflag = False
    pressflag = False
    peflag = False
    tempbias = False
    #: what its evaluation needs from the step's force evaluation
    demand = NOTHING

    def __init__(self, compute_id: str, group: str = "all", bit: int = 1):
        self.id, self.group, self.bit = compute_id, group, bit
        self._cache = {}

    @classmethod
    def from_args(cls, compute_id, group, bit, args, sim):
        """The compute from the words after ``compute ID GROUP STYLE`` (LAMMPS's syntax)."""
        if args:
            raise MdgpuError(f"Illegal compute {cls.style} command: takes no further arguments")
        return cls(compute_id, group, bit)

    def init(self, sim) -> None:
        """Called at the set-up of every run (LAMMPS's init/setup: dof counts, references)."""

    # --- invocation with LAMMPS's once-per-step rule ------------------------------------
    def _cached(self, kind, sim, fn):
        key = (kind, sim.step)
        if key not in self._cache:
            self._cache = {k: v for k, v in self._cache.items() if k[1] == sim.step}
            self._cache[key] = fn(sim)
        return self._cache[key]

    def scalar(self, sim) -> float:
        if not self.scalar_flag:
            raise MdgpuError(f"Compute {self.id} does not compute a scalar")
        return self._cached("scalar", sim, self.compute_scalar)

    def vector(self, sim):
        if not self.vector_flag:
            raise MdgpuError(f"Compute {self.id} does not compute a vector")
        return self._cached("vector", sim, self.compute_vector)

    def peratom(self, sim):
        if not self.peratom_flag:
            raise MdgpuError(f"Compute {self.id} does not compute per-atom values")
        return self._cached("peratom", sim, self.compute_peratom)

    def clear(self):
        """Forget cached values (the state changed within a step, e.g. by a thermostat)."""
        self._cache = {}

    # --- what subclasses implement -------------------------------------------------------
    def compute_scalar(self, sim) -> float:
        raise NotImplementedError

    def compute_vector(self, sim):
        raise NotImplementedError

    def compute_peratom(self, sim):
        raise NotImplementedError


def find(sim, compute_id: str) -> Compute:
    """The compute called ``compute_id``, or LAMMPS's refusal."""
    comp = getattr(sim, "computes", {}).get(compute_id)
    if comp is None:
        raise MdgpuError(f"Could not find compute ID {compute_id}")
    return comp
