"""numba.cuda backend: device cell sorts (seed 4.2-4.3 bucket sorts, counting, radix), full
neighbour list or cell-direct pair forces in double / mixed / single, fused velocity Verlet,
device reductions and a device-side rebuild decision. See ``backend.py``."""
from .backend import CUDABackend, FORCE_PATHS
from .cell_list import VARIANTS as SORT_VARIANTS

__all__ = ["CUDABackend", "FORCE_PATHS", "SORT_VARIANTS"]
