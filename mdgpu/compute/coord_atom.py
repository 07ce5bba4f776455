"""compute coord/atom cutoff RC [group G] [typeN ...]: each atom's number of neighbours
closer than RC (distance units), counting atoms of group G (default all) and of each type
range (one column per range; none given: one column, all types); 0 outside the group.

Counted on the host over the periodic images within RC, a chunked O(N^2 x images) sweep
(neighbour lists are the backends' and do not come back from the device)."""
from __future__ import annotations

import numpy as np

from ..errors import MdgpuError, NotSupportedError
from ..parse import number, type_bounds
from ..styles import compute_style
from ._peratom import group_bit
from .base import Compute

CHUNK = 256


def image_shifts(L, cut, periodic):
    """Image vectors n*L with |n_d| <= ceil(cut / L_d) along periodic dimensions."""
    ranges = [np.arange(-int(np.ceil(cut / L[d])), int(np.ceil(cut / L[d])) + 1) if periodic[d] else np.zeros(1)
              for d in range(3)]
    g = np.stack(np.meshgrid(*ranges, indexing="ij"), axis=-1).reshape(-1, 3)
    return g * L


def tilted_shifts(box, cut):
    """Image vectors of a triclinic box (atoms wrapped inside it) that can be within ``cut``."""
    reach = box.lamda_cutoff(cut)
    ranges = [np.arange(-int(np.ceil(reach[d])), int(np.ceil(reach[d])) + 1) if box.image_periodic[d] else np.zeros(1)
              for d in range(3)]
    return box.image_shift(np.stack(np.meshgrid(*ranges, indexing="ij"), axis=-1).reshape(-1, 3))


@compute_style("coord/atom")
class ComputeCoordAtom(Compute):
    peratom_flag = True

    @classmethod
    def from_args(cls, compute_id, group, bit, args, sim):
        if len(args) < 2:
            raise MdgpuError("Illegal compute coord/atom command")
        if args[0] == "orientorder":
            raise NotSupportedError("compute coord/atom orientorder is not supported by mdgpu")
        if args[0] != "cutoff":
            raise MdgpuError("Invalid cstyle in compute coord/atom")
        comp = cls(compute_id, group, bit)
        comp.cutoff = number(args[1], "compute coord/atom cutoff")
        rest = list(args[2:])
        comp.jbit = 1
        if len(rest) >= 2 and rest[0] == "group":
            comp.jbit = group_bit(sim, rest[1], "Compute coord/atom group2")
            rest = rest[2:]
        ntypes = sim.state.ntypes
        comp.ranges = [type_bounds(w, ntypes) for w in rest] or [(1, ntypes)]
        comp.size_peratom_cols = 0 if len(comp.ranges) == 1 else len(comp.ranges)
        return comp

    def init(self, sim):
        if sim.pair is None:
            raise MdgpuError("Compute coord/atom requires a pair style be defined")
        tables = getattr(sim, "tables", None)  # set at a run's set-up, before computes' init
        if tables is not None and self.cutoff > tables.cut_max:
            raise MdgpuError("Compute coord/atom cutoff is longer than pairwise cutoff")

    def compute_peratom(self, sim):
        st = sim.state
        n = st.natoms
        ncol = len(self.ranges)
        out = np.zeros((n, ncol))
        if n:
            # Positions mapped into the box (LAMMPS's ghosts are image copies of them).
            x, _ = st.wrapped()
            isel = np.flatnonzero(st.in_group(self.bit))
            jsel = np.flatnonzero(st.in_group(self.jbit))
            xj, tj = x[jsel], st.types[jsel]
            onehot = np.stack([(tj >= lo) & (tj <= hi) for lo, hi in self.ranges], axis=1).astype(np.float64)
            cutsq = self.cutoff * self.cutoff
            # LAMMPS counts through its neighbour list, which leaves excluded type pairs out
            keep = np.ones((st.ntypes + 1, st.ntypes + 1), dtype=bool)
            for a, b in sim.neighbor.exclude:
                keep[a, b] = keep[b, a] = False
            ti = st.types
            shifts = (tilted_shifts(st.box, self.cutoff) if st.box.triclinic
                      else image_shifts(st.box.lengths, self.cutoff, st.box.image_periodic))
            for s in shifts:
                self_image = not s.any()
                xs = xj + s
                for a in range(0, len(isel), CHUNK):
                    rows = isel[a:a + CHUNK]
                    d = x[rows, None, :] - xs[None, :, :]
                    close = (d * d).sum(axis=2) < cutsq
                    if self_image:
                        close &= rows[:, None] != jsel[None, :]
                    if not keep.all():
                        close &= keep[ti[rows][:, None], tj[None, :]]
                    out[rows] += close.astype(np.float64) @ onehot
        return out[:, 0].copy() if self.size_peratom_cols == 0 else out
