"""mdgpu: Lennard-Jones molecular dynamics from LAMMPS input scripts on numba backends."""
from .errors import InputError, MdgpuError
from . import numba_cache as _numba_cache

_numba_cache.install()  # a corrupt numba cache entry is rebuilt, never a failure of every run
from .simulation import Simulation
from .builders import lj_fluid, lj_fluid_script
from .lammps import script as _lammps_frontend  # noqa: F401  (registers Simulation.from_lammps)
from .sweep import sweep  # dask is imported only when a sweep runs

__version__ = "0.1.0"
__all__ = ["Simulation", "lj_fluid", "lj_fluid_script", "MdgpuError", "InputError", "sweep", "__version__"]
