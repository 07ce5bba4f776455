"""Ensembles of runs on Dask: ``mdgpu.sweep(input, variables={...})`` (see runner.sweep)."""
from .grid import combinations, parse_values, run_key
from .runner import sweep

__all__ = ["sweep", "parse_values", "combinations", "run_key"]
