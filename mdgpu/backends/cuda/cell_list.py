"""Cell-ordered atom arrays from per-atom cell indices, by one of four device sorts.

  bucket         seed 4.2 plain atomicExch linked lists, then lists to arrays (seed 4.3)
  bucket_shared  seed 4.2 shared-memory variant, then lists to arrays
  counting       atomicAdd counts, scan, atomicAdd scatter
  radix          LSD radix sort of (cell, id) keys, 4 bits a pass (deterministic order)
All yield ``cell_start`` (ncells + 1: first slot of each cell, N at the end) and
``cell_atoms`` (N: atoms in cell order). Every launch is gated by ``ctl[gate]``; buffers are
allocated once per (N, ncells), so the same launches can be enqueued every step.

``ncells`` is a capacity: on a changing box the device re-grids at every build (regrid.py)
to any ncx * ncy * ncz up to it, which the host does not know. Flat cell indices stay below
the live count and the cells above it are empty, so every pass (fill, count, scan, scatter,
radix passes) simply runs over the capacity: cell_start[c] = N for every c past the live
grid, and no launch argument depends on the live grid.
"""
from __future__ import annotations

import numpy as np
from numba import cuda

from .precision import BLOCK, blocks
from .radix_sort import RADIX_BITS
from .scan import ScanPlan

VARIANTS = ("bucket", "bucket_shared", "counting", "radix")


class CellList:
    def __init__(self, launch, kernels, n, ncells, variant="bucket_shared"):
        if variant not in VARIANTS:
            raise ValueError(f"unknown cell sort {variant!r}; choose from {', '.join(VARIANTS)}")
        self.L = launch
        self.k = kernels
        self.n = n
        self.ncells = ncells
        self.variant = variant
        i32 = np.int32
        self.cell_start = cuda.device_array(ncells + 1, dtype=i32)
        self.scan = ScanPlan(kernels, ncells + 1, launch)
        if variant in ("bucket", "bucket_shared"):
            self.head = cuda.device_array(ncells, dtype=i32)
            self.nxt = cuda.device_array(max(1, n), dtype=i32)
            self.counts = cuda.device_array(ncells, dtype=i32)
            self.cell_atoms = cuda.device_array(max(1, n), dtype=i32)
        elif variant == "counting":
            self.counts = cuda.device_array(ncells, dtype=i32)
            self.fill = cuda.device_array(ncells, dtype=i32)
            self.cell_atoms = cuda.device_array(max(1, n), dtype=i32)
        else:
            self.passes = (max(ncells - 1, 0).bit_length() + RADIX_BITS - 1) // RADIX_BITS
            self.nblocks = blocks(n)
            self.hist = cuda.device_array(16 * self.nblocks, dtype=i32)
            self.slots = cuda.device_array(16 * self.nblocks + 1, dtype=i32)
            self.hist_scan = ScanPlan(kernels, 16 * self.nblocks + 1, launch)
            self.keys = [cuda.device_array(max(1, n), dtype=i32) for _ in range(2)]
            self.vals = [cuda.device_array(max(1, n), dtype=i32) for _ in range(2)]
            # The pass count is fixed per grid, so the result buffer is known in advance.
            self.cell_atoms = self.vals[self.passes % 2]

    def run(self, ctl, gate, cell_of):
        n, nc, L, k = self.n, self.ncells, self.L, self.k
        if self.variant in ("bucket", "bucket_shared"):
            L(k.fill_int, blocks(nc), ctl, gate, self.head, -1, nc)
            sort = k.bucket_plain if self.variant == "bucket" else k.bucket_shared
            L(sort, blocks(n), ctl, gate, cell_of, n, self.head, self.nxt)
            L(k.count_lists, blocks(nc), ctl, gate, self.head, self.nxt, nc, self.counts)
            self.scan.run(ctl, gate, self.counts, nc, self.cell_start)
            L(k.scatter_lists, blocks(nc), ctl, gate, self.head, self.nxt, nc, self.cell_start, self.cell_atoms)
        elif self.variant == "counting":
            L(k.fill_int, blocks(nc), ctl, gate, self.counts, 0, nc)
            L(k.fill_int, blocks(nc), ctl, gate, self.fill, 0, nc)
            L(k.count_cells, blocks(n), ctl, gate, cell_of, n, self.counts)
            self.scan.run(ctl, gate, self.counts, nc, self.cell_start)
            L(k.scatter_counting, blocks(n), ctl, gate, cell_of, n, self.cell_start, self.fill, self.cell_atoms)
        else:
            self._radix(ctl, gate, cell_of)

    def _radix(self, ctl, gate, cell_of):
        n, nc, L, k, nb = self.n, self.ncells, self.L, self.k, self.nblocks
        L(k.iota, blocks(n), ctl, gate, self.vals[0], n)
        keys_in, vals_in = cell_of, self.vals[0]
        for p in range(self.passes):
            keys_out, vals_out = self.keys[(p + 1) % 2], self.vals[(p + 1) % 2]
            shift = p * RADIX_BITS
            L(k.radix_histogram, nb, ctl, gate, keys_in, n, shift, nb, self.hist)
            self.hist_scan.run(ctl, gate, self.hist, 16 * nb, self.slots)
            L(k.radix_scatter, nb, ctl, gate, keys_in, vals_in, n, shift, nb, self.slots, keys_out, vals_out)
            keys_in, vals_in = keys_out, vals_out
        if n == 0:
            L(k.fill_int, blocks(nc + 1), ctl, gate, self.cell_start, 0, nc + 1)
        else:
            L(k.cell_bounds, blocks(n), ctl, gate, keys_in, n, nc, self.cell_start)
