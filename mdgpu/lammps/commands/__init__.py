"""The command set as one class, assembled from topic mixins.

Each ``cmd_<name>`` method implements one LAMMPS command with LAMMPS's defaults. A handler
raises :class:`MdgpuError` with the reason; the script runner adds file, line and command.
"""
from __future__ import annotations

from ...errors import MdgpuError, NotSupportedError
from ...simulation import Simulation
from ..lattice import Lattice
from ..region import Region
from .atoms import AtomCommands
from .change_box import ChangeBoxCommands
from .common import LAMMPS_COMMANDS, LAMMPS_FIXES, type_bounds  # noqa: F401
from .computes import ComputeCommands
from .data import DataCommands
from .decomposition import DecompositionCommands
from .delete import DeleteCommands
from .fixes import FixCommands
from .geometry import GeometryCommands
from .interactions import InteractionCommands
from .minimize import MinimizeCommands
from .output import OutputCommands
from .restart import RestartCommands
from .run import RunCommands
from .set_atoms import SetCommands
from .settings import SettingsCommands


class Commands(SettingsCommands, GeometryCommands, AtomCommands, InteractionCommands, FixCommands,
               OutputCommands, RunCommands, DataCommands, SetCommands,
               DeleteCommands, MinimizeCommands, ComputeCommands, RestartCommands, ChangeBoxCommands,
               DecompositionCommands):
    """Holds what the script set up so far; ``sim.state`` is None until ``create_box``."""

    def __init__(self, sim: Simulation, variables, skip_runs=False, protect=()):
        self.sim = sim
        self.vars = variables
        self.lattice = Lattice("none", 1.0)  # LAMMPS's default lattice
        self.regions: dict[str, Region] = {}
        self.skip_runs = skip_runs
        # The runner's list of files read (shared: a read_data adds to it for every output)
        self.protect = protect if isinstance(protect, list) else list(protect)

    def _box_created(self):
        """Called once the box exists: apply settings that needed the type count."""
        pair = self.sim.pair
        if pair is not None and pair.ntypes is None:
            pair.allocate(self.sim.state.ntypes)  # a pair_style given before the box

    # --- helpers shared by the mixins ---------------------------------------------------
    @property
    def out(self):
        return self.sim.output

    def _need_box(self):
        if self.sim.state is None:
            raise MdgpuError("the simulation box is not defined yet (create_box comes first)")
        return self.sim.state

    def _no_box(self, cmd):
        if self.sim.state is not None:
            raise MdgpuError(f"{cmd} must come before the simulation box is defined")

    def _group(self, name):
        """Mask bit of an existing group."""
        return self.sim.groups.bit(name)
