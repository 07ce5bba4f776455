"""``compute ID GROUP pair/local value1 value2 ... [cutoff type|radius]``: LAMMPS's per-pair
local values for every pair of group atoms within the pair style's cutoff of their types:
dist (distance), eng (pair energy, the offset of pair_modify shift included), force (f/r times
r: positive is repulsive), fx fy fz (the force on atom I, I the pair's lower atom id, J the
other: del = x_I - x_J). One value: a local vector, several: a local array (rows x values).

Evaluated on the host over the periodic images within the largest cutoff (a chunked sweep;
the backends' neighbour lists stay on the device), with the pair style's own per-pair
evaluator, float64. LAMMPS lists the rows in its neighbour-list order; mdgpu by (lower id,
higher id, image): the rows are the same set, their order is not LAMMPS's.
"""
from __future__ import annotations

import numpy as np

from ..errors import MdgpuError, NotSupportedError
from ..styles import compute_style
from .base import Compute
from .coord_atom import image_shifts, tilted_shifts

VALUES = ("dist", "eng", "force", "fx", "fy", "fz")
CHUNK = 256


@compute_style("pair/local")
class ComputePairLocal(Compute):
    local_flag = True

    def __init__(self, compute_id, group, bit, values):
        super().__init__(compute_id, group, bit)
        self.values = values
        self.size_local_cols = 0 if len(values) == 1 else len(values)

    @classmethod
    def from_args(cls, compute_id, group, bit, args, sim):
        if not args:
            raise MdgpuError("Illegal compute pair/local command")
        values, k = [], 0
        while k < len(args) and args[k] != "cutoff":
            w = args[k]
            if w in VALUES:
                values.append(w)
            elif w.startswith("p") and w[1:].isdigit():
                raise NotSupportedError(f"compute pair/local {w} (pair style single extra values) is not "
                                        "supported by mdgpu")
            else:
                raise MdgpuError(f"Invalid keyword {w} in compute pair/local command")
            k += 1
        while k < len(args):
            if k + 2 > len(args):
                raise MdgpuError("Illegal compute pair/local command")
            if args[k + 1] == "radius":
                raise MdgpuError("Compute pair/local requires atom attribute radius")
            if args[k + 1] != "type":
                raise MdgpuError(f"Illegal compute pair/local command: unknown cutoff {args[k + 1]}")
            k += 2
        if not values:
            raise MdgpuError("Illegal compute pair/local command")
        return cls(compute_id, group, bit, values)

    def init(self, sim):
        if sim.pair is None:
            raise MdgpuError("No pair style is defined for compute pair/local")

    # --- invocation (cached once per step, as the other kinds) ---------------------------
    def local(self, sim):
        """Rows x values (one value: a vector of rows)."""
        return self._cached("local", sim, self.compute_local)

    @property
    def size_local_rows(self):
        vals = next((v for k, v in self._cache.items() if k[0] == "local"), None)
        return 0 if vals is None else len(vals)

    def compute_local(self, sim):
        st = sim.state
        sim.backend.sync_to_host(st)
        tables = sim.tables if getattr(sim, "tables", None) is not None else sim.pair.tables()
        i, j, d = self._pairs(st, tables)
        rsq = (d * d).sum(axis=1)
        ti, tj = st.types[i], st.types[j]
        fpair, eng = self._evaluate(tables, rsq, ti, tj)
        r = np.sqrt(rsq)
        cols = {"dist": r, "eng": eng, "force": r * fpair, "fx": d[:, 0] * fpair, "fy": d[:, 1] * fpair,
                "fz": d[:, 2] * fpair}
        out = np.stack([cols[v] for v in self.values], axis=1) if len(i) else np.zeros((0, len(self.values)))
        return out[:, 0] if self.size_local_cols == 0 else out

    @staticmethod
    def _evaluate(tables, rsq, ti, tj):
        if len(rsq) == 0:
            return np.zeros(0), np.zeros(0)
        p = tables.params(tables.coeff, ti, tj)
        try:
            fpair, eng = tables.evaluate(rsq, p, np.float64(1.0))
            return np.broadcast_to(fpair, rsq.shape).astype(np.float64), np.broadcast_to(eng, rsq.shape).astype(np.float64)
        except (TypeError, ValueError):  # a style whose evaluator branches per pair
            out = [tables.evaluate(float(rsq[k]), tables.params(tables.coeff, int(ti[k]), int(tj[k])), np.float64(1.0))
                   for k in range(len(rsq))]
            return np.array([o[0] for o in out], dtype=np.float64), np.array([o[1] for o in out], dtype=np.float64)

    def _pairs(self, st, tables):
        """(i, j, x_i - x_j) of every pair image inside its type pair's cutoff, both in the
        group, i the lower id; each pair image once."""
        box = st.box
        sel = np.flatnonzero(st.in_group(self.bit))
        sel = sel[np.argsort(st.ids[sel], kind="stable")]
        x = np.asarray(st.x, dtype=np.float64)
        cut = float(tables.cut_max)
        shifts = tilted_shifts(box, cut) if box.triclinic else image_shifts(box.lengths, cut, box.periodic)
        zero = int(np.flatnonzero((shifts == 0.0).all(axis=1))[0])
        out_i, out_j, out_d = [], [], []
        types = st.types
        for a in range(0, len(sel), CHUNK):
            ii = sel[a:a + CHUNK]
            for s, shift in enumerate(shifts):
                # pairs (i, j) with j later in id order; a pair with itself only through
                # the images on one side (s after the zero shift), so each image counts once
                d = x[ii][:, None, :] - (x[sel][None, :, :] + shift)
                rsq = (d * d).sum(axis=2)
                later = np.arange(a, a + len(ii))[:, None] < np.arange(len(sel))[None, :]
                same = np.arange(a, a + len(ii))[:, None] == np.arange(len(sel))[None, :]
                keep = later | (same & (s > zero))
                keep &= rsq < tables.cutsq[types[ii][:, None], types[sel][None, :]]
                p, q = np.nonzero(keep)
                if len(p):
                    out_i.append(ii[p])
                    out_j.append(sel[q])
                    out_d.append(d[p, q])
        if not out_i:
            return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros((0, 3))
        i, j, dd = np.concatenate(out_i), np.concatenate(out_j), np.concatenate(out_d)
        order = np.lexsort((st.ids[j], st.ids[i]))  # stable: images of one pair keep their order
        return i[order], j[order], dd[order]
