"""Shared pieces of the cuda backend's per-atom fix primitives (fix indent, fix wall/region and
the group sums of unwrapped positions): the float64 rows (nrows x N, one column an atom) a
kernel writes its per-atom terms to, their sum on the device (rows_partial + group_final into a
scalars array, so a step reads nothing back), and the single-precision refusal of primitives
whose geometry is in absolute coordinates."""
from __future__ import annotations

import numpy as np
from numba import cuda

from ...errors import NotSupportedError


def need_absolute_positions(backend, what):
    """Refuse ``what`` when the device keeps positions relative to the box origin (single
    precision, see origin.py): its geometry is in absolute coordinates."""
    if getattr(backend, "_shifted", False):
        raise NotSupportedError(f"{what} in single precision is not supported on the cuda backend yet "
                                "(its positions are relative to the box origin): use --precision mixed")


def rows(backend, name, nrows):
    """The backend's float64 rows ``name`` (nrows x at least N), allocated once and reused."""
    out = getattr(backend, name, None)
    if out is None or out.shape[0] != nrows or out.shape[1] < max(backend.n, 1):
        out = cuda.device_array((nrows, max(backend.n, 1)), dtype=np.float64)
        setattr(backend, name, out)
    return out


def sum_rows(backend, out, nrows, sc, slot, scale=1.0):
    """sc[slot + r] = scale * the sum over atoms of row r, for r < nrows (on the device)."""
    from .precision import blocks
    from .reduce import REDUCE_BLOCKS
    nb = min(REDUCE_BLOCKS, blocks(backend.n))
    backend._launch(backend.k.rows_partial, nb, out, nrows, backend.n, backend.group_partials)
    backend._launch(backend.k.group_final, 1, backend.group_partials, nrows, nb, float(scale), sc.data, int(slot))
