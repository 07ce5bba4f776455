"""The atom id -> random-stream slot table of a fix that draws per-atom numbers in LAMMPS's
storage order (fix langevin, fix wall/reflect/stochastic): slot k is the k-th group atom in
``sim.stream_order()``; device kernels find an atom's numbers through it, so it follows
reorders of storage by id. Rebuilt (and uploaded) only when that order changed."""
from __future__ import annotations

import numpy as np


def refresh_slots(fix, sim):
    """Set ``fix.slots`` (backend int32 array, -1 outside the group) and ``fix._stream_ids``."""
    st = sim.state
    order = sim.stream_order()
    ids = st.ids[order[st.in_group(fix.bit)[order]]]
    if fix._stream_ids is not None and np.array_equal(ids, fix._stream_ids):
        return
    table = np.full(int(st.ids.max()) + 1 if st.natoms else 1, -1, dtype=np.int32)
    table[ids] = np.arange(len(ids), dtype=np.int32)
    fix.slots = sim.backend.scalars(table, dtype=np.int32)
    fix._stream_ids = ids
