"""Precision modes of the cuda backend and the memory layout every kernel module shares.

Layout (all device arrays C-contiguous):
  per-atom vectors  (3, N)  component-major ("structure of arrays"): thread i reads x[0, i],
                            x[1, i], x[2, i], so a warp's loads of one component are coalesced
  per-atom scalars  (N,)    types int32, ids int64, cell_of int32
  image flags       (3, N)  int32
  cell arrays       head (ncells,) int32, cell_start (ncells + 1,) int32, cell_atoms (N,) int32
  neighbour list    (stride, N) int32: entry k of atom i at nbr[k, i] (coalesced across i)
  pair tables       (ntypes + 1, ntypes + 1), 1-based like LAMMPS
  control block     ctl (NCTL,) int32, see ``control.py``

Precision per mode:
  mode    positions/velocities  pair math  force/energy accumulators
  double  float64               float64    float64
  mixed   float64               float32    float64   (separation formed in float64, then rounded)
  single  float32               float32    float32   (positions and box bounds relative to
                                                      the box's lower corner: origin.py)
In float32 paths every literal is a numpy float32 constant bound at kernel-factory time:
a bare Python float literal would promote the expression to float64 in numba.
"""
from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Precision:
    mode: str
    store: type    # positions, velocities, masses, shift vectors, neighbour cutoffs
    pair: type     # pair arithmetic and the style's coefficient table
    acc: type      # forces and per-atom energy / virial

    @property
    def key(self) -> str:
        return self.mode


# Storage and accumulator dtypes coincide in every mode (the kinetic-energy rows reuse the
# accumulator reduction); only the pair dtype differs.
PRECISION = {
    "double": Precision("double", np.float64, np.float64, np.float64),
    "mixed": Precision("mixed", np.float64, np.float32, np.float64),
    "single": Precision("single", np.float32, np.float32, np.float32),
}

# Threads per block for every kernel; the shared-memory kernels size their arrays by it.
# The CUDA simulator runs every thread of a block as a Python thread, idle ones included: the
# tests' systems (tens of atoms) run there in blocks of 32, still several blocks per launch.
BLOCK = 32 if os.environ.get("NUMBA_ENABLE_CUDASIM") == "1" else 128


def blocks(n: int, per_block: int = BLOCK) -> int:
    """Blocks to cover n work items (at least one: a zero-block launch is an error)."""
    return max(1, (n + per_block - 1) // per_block)
