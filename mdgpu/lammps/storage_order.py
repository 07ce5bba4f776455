"""LAMMPS's atom storage order, tracked beside mdgpu's own (one process, no MPI).

Atoms enter LAMMPS in creation order and are reordered by its sort bins (half the list
cutoff) at every run's set-up and every 1000 steps. Anything that consumes a random stream
per atom in storage order (fix langevin, velocity loop local) walks atoms in this order, so
the streams land on the same atoms as in LAMMPS. Installed on the Simulation as its
``order_tracker`` by the script runner.
"""
from __future__ import annotations

import numpy as np

from ..reporting import OrderTracker


class LammpsStorageOrder(OrderTracker):
    def __init__(self):
        self.ids = None  # atom ids in LAMMPS's storage order

    def order(self, sim) -> np.ndarray:
        """Storage indices of the atoms in the order LAMMPS would store them."""
        st = sim.state
        ids = self.ids
        if ids is None or len(ids) != st.natoms:
            known = set(ids.tolist()) if ids is not None else set()
            new = np.sort(np.array([i for i in st.ids.tolist() if i not in known], dtype=np.int64))
            ids = new if ids is None else np.concatenate([ids[np.isin(ids, st.ids)], new])
            self.ids = ids
        where = np.empty(int(st.ids.max()) + 1 if st.natoms else 0, dtype=np.int64)
        where[st.ids] = np.arange(st.natoms)
        return where[ids]

    def on_sort(self, sim) -> None:
        st = sim.state
        if st.natoms == 0:
            return
        order = self.order(sim)
        binsize = 0.5 * (sim.tables.cut_max + sim.neighbor.skin)
        if binsize <= 0.0:
            return
        lo, L = st.box.lo, st.box.lengths
        if st.box.triclinic:  # LAMMPS bins a tilted box's atoms in its bounding box
            lo, hi = st.box.bounds
            L = hi - lo
        nbin_f = np.maximum(np.floor(L * (1.0 / binsize)), 1.0)
        if st.box.dimension == 2:
            nbin_f[2] = 1.0  # LAMMPS sorts 2-D systems in one layer of bins
        if not 1.0 < float(np.prod(nbin_f)) < 2.0**31:  # one bin: no reorder; too many: the build refuses
            return
        nbin = nbin_f.astype(np.int64)
        bininv = nbin / L
        x = st.wrapped()[0][order]  # LAMMPS sorts wrapped atoms; the state itself is left alone
        idx = np.clip(((x - lo) * bininv).astype(np.int64), 0, nbin - 1)
        ibin = (idx[:, 2] * nbin[1] + idx[:, 1]) * nbin[0] + idx[:, 0]
        self.ids = st.ids[order[np.argsort(ibin, kind="stable")]]

    def on_lost(self, sim, lost_ids) -> None:
        """Atoms leaving through non-periodic faces: LAMMPS's exchange walks its storage one
        dimension at a time and fills each leaver's slot with its last atom."""
        st = sim.state
        order = self.order(sim)
        ids = st.ids[order].copy()
        pos = st.x[order]
        gone = np.isin(ids, lost_ids)
        box = st.box
        n = len(ids)
        slot = np.arange(n)  # slot -> row of ids/pos
        for d in range(3):
            if box.periodic[d]:
                continue
            out = gone & ((pos[:, d] < box.lo[d]) | (pos[:, d] >= box.hi[d]))
            i = 0
            while i < n:
                if out[slot[i]]:
                    slot[i] = slot[n - 1]
                    n -= 1
                else:
                    i += 1
        self.ids = ids[slot[:n]]
