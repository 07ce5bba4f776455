"""Shared pieces of the cuda backend's per-atom fix primitives (fix indent, fix wall/region and
the group sums of unwrapped positions): the float64 rows (nrows x N, one column an atom) a
kernel writes its per-atom terms to, their sum on the device (rows_partial + group_final into a
scalars array, so a step reads nothing back), and the origin a kernel adds to the stored
positions when its geometry is in absolute coordinates.

Precision of that origin (single precision, origin.py): the device stores x as float32
relative to the origin o, exact in float64 once widened; the kernels form x + o in float64
and evaluate the indenter or region (whose parameters are the fix's float64 host values, in
absolute coordinates, as on the cpu backend) there. That sum rounds at eps64 |o| / 2, below
the stored position's own float32 spacing eps32 L / 2 for any |o| < 2^29 L, so the forces and
energies differ from the cpu backend's (float64 master positions) only by the float32
rounding of the positions relative to the box, as every other single-precision quantity does.
In double and mixed o is zero and x + 0.0 is x: the same bits as before."""
from __future__ import annotations

import numpy as np
from numba import cuda


def origin_args(backend):
    """(o0, o1, o2): the device frame's origin as float64 launch arguments (zero but in single
    precision)."""
    o = backend.origin
    return float(o[0]), float(o[1]), float(o[2])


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
