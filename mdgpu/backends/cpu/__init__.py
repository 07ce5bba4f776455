"""numba CPU backend: ghost atoms, counting-sort cell list, half neighbour list, pair forces, Verlet."""
from .backend import CPUBackend

__all__ = ["CPUBackend"]
