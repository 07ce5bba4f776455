"""The minimiser's per-atom vector algebra on the device (the interface of
backends/host_min_vectors.py): the line search's x0, g, h and the rebuild check's xhold live
next to the backend's x, v, f; nothing per-atom crosses to the host during a minimisation.

Layout as ``precision.py``: x, v (3, N) storage dtype, f (3, N) accumulator dtype, types
(N,) int32, mass (ntypes + 1,) storage dtype; the minimiser's own vectors are one float64
array ``vecs`` (4, 3, N): x0, g, h, xhold. A vector is named to a kernel by its source code
(X, V, F, then 3 + its row of ``vecs``). Precision: the algebra runs in float64 (LAMMPS's
minimiser vectors are doubles) and is rounded to the storage dtype only where it writes x or
v; reductions accumulate in float64 in a fixed order (grid-stride slices, a shared-memory
tree, then one block over the block partials), so the same input gives the same bits, and
return a few float64 scalars to the host (the only transfer of an evaluation).

Positions are those of the device frame (relative to the single-precision origin: origin.py);
x0 and xhold are copies of them, so the differences the minimiser forms do not see the origin.
A neighbour build that reorders atoms into cell order permutes ``vecs`` with the same
permutation, gated like the reorder itself (``enqueue_permute``): the vectors travel with
their atoms as LAMMPS's fix MINIMIZE per-atom arrays do at an atom sort.
"""
from __future__ import annotations

import math

import numpy as np
from numba import cuda, float64

from ..host_min_vectors import ABSMAX, ATOM_SQMAX, DOT, OWN, SQMAX
from .precision import BLOCK, blocks
from .reduce import REDUCE_BLOCKS

X, V, F = range(3)
SOURCE = {"x": X, "v": V, "f": F, **{name: 3 + k for k, name in enumerate(OWN)}}
MAXOPS = 3
# kernel-side kinds: sums of products, maxima of |a|, of |a|^2 per atom, of |a - b|^2 per atom
K_DOT, K_ABSMAX, K_ATOM_SQ, K_ATOM_DIFF = range(4)
_CACHE = {}


def _load(x, v, f, vecs, s, d, i):
    if s == X:
        return float64(x[d, i])
    if s == V:
        return float64(v[d, i])
    if s == F:
        return float64(f[d, i])
    return vecs[s - 3, d, i]


def _term(x, v, f, vecs, kind, a, b, i):
    """The contribution of atom i to one reduction (float64)."""
    if kind == K_DOT:
        acc = 0.0
        for d in range(3):
            acc += _load_dev(x, v, f, vecs, a, d, i) * _load_dev(x, v, f, vecs, b, d, i)
        return acc
    if kind == K_ABSMAX:
        m = 0.0
        for d in range(3):
            m = max(m, abs(_load_dev(x, v, f, vecs, a, d, i)))
        return m
    acc = 0.0
    for d in range(3):
        q = _load_dev(x, v, f, vecs, a, d, i)
        if kind == K_ATOM_DIFF:
            q -= _load_dev(x, v, f, vecs, b, d, i)
        acc += q * q
    return acc


_load_dev = cuda.jit(device=True, inline=True)(_load)


def _tree(sh, t, nops, k0, k1, k2):
    """block_tree.rows_tree_sum of the first ``nops`` rows of sh, a row reducing by its kind
    (K_DOT: sum, else maximum); thread 0 reads the results without another barrier."""
    h = BLOCK // 2
    while h > 0:
        cuda.syncthreads()
        if t < h:
            for r in range(nops):
                kind = k0 if r == 0 else (k1 if r == 1 else k2)
                if kind == K_DOT:
                    sh[r, t] += sh[r, t + h]
                else:
                    sh[r, t] = max(sh[r, t], sh[r, t + h])
        h //= 2


def make_min_kernels(prec):
    if prec.mode in _CACHE:
        return _CACHE[prec.mode]
    S = prec.store
    term = cuda.jit(device=True, inline=True)(_term)
    tree = cuda.jit(device=True, inline=True)(_tree)

    def min_combine(x, v, f, vecs, types, mass, n, dst, a, sa, b, sb, per_mass):
        """dst = a * sa + b_i * sb, b_i = b / m_i when ``per_mass`` else b; the sa term is
        left out when a == 0 and the sb term when b == 0 (no 0 * inf)."""
        i = cuda.grid(1)
        if i >= n:
            return
        c = b
        if per_mass:
            c = b / float64(mass[types[i]])
        for d in range(3):
            val = 0.0
            if b != 0.0:
                val = c * _load_dev(x, v, f, vecs, sb, d, i)
            if a != 0.0:
                val = a * _load_dev(x, v, f, vecs, sa, d, i) + val
            if dst == X:
                x[d, i] = S(val)
            elif dst == V:
                v[d, i] = S(val)
            else:
                vecs[dst - 3, d, i] = val

    def min_reduce(x, v, f, vecs, n, nops, k0, a0, b0, k1, a1, b1, k2, a2, b2, partial):
        """Block partials of up to MAXOPS reductions (kind, a, b) into partial[op, block]."""
        sh = cuda.shared.array((MAXOPS, BLOCK), float64)
        t = cuda.threadIdx.x
        for r in range(MAXOPS):
            if r >= nops:
                break
            kind, a, b = k0, a0, b0
            if r == 1:
                kind, a, b = k1, a1, b1
            elif r == 2:
                kind, a, b = k2, a2, b2
            acc = 0.0
            for i in range(cuda.blockIdx.x * BLOCK + t, n, cuda.gridDim.x * BLOCK):
                q = term(x, v, f, vecs, kind, a, b, i)
                acc = acc + q if kind == K_DOT else max(acc, q)
            sh[r, t] = acc
        tree(sh, t, nops, k0, k1, k2)
        if t == 0:
            for r in range(nops):
                partial[r, cuda.blockIdx.x] = sh[r, 0]

    def min_reduce_final(partial, nb, nops, k0, k1, k2, out):
        """One block: out[op] = the sum (or maximum) of partial[op, :nb]."""
        sh = cuda.shared.array((MAXOPS, BLOCK), float64)
        t = cuda.threadIdx.x
        for r in range(nops):
            kind = k0 if r == 0 else (k1 if r == 1 else k2)
            acc = 0.0
            for k in range(t, nb, BLOCK):
                acc = acc + partial[r, k] if kind == K_DOT else max(acc, partial[r, k])
            sh[r, t] = acc
        tree(sh, t, nops, k0, k1, k2)
        if t == 0:
            for r in range(nops):
                out[r] = sh[r, 0]

    def min_reset_x0(x, vecs, n, tri, p0, p1, p2, l0, l1, l2, yz, xz, xy):
        """x0 = x + the periodic image of x0 - x nearest to it (a rebuild's wrap moved x):
        orthogonal: per periodic dimension, the whole box lengths the difference spans;
        triclinic: Domain::minimum_image (z, then y, then x, tilts carried along)."""
        i = cuda.grid(1)
        if i >= n:
            return
        d0 = vecs[0, 0, i] - float64(x[0, i])
        d1 = vecs[0, 1, i] - float64(x[1, i])
        d2 = vecs[0, 2, i] - float64(x[2, i])
        if tri:
            if p2:
                for _ in range(64):
                    if abs(d2) <= 0.5 * l2:
                        break
                    sgn = 1.0 if d2 < 0.0 else -1.0
                    d2 += sgn * l2
                    d1 += sgn * yz
                    d0 += sgn * xz
            if p1:
                for _ in range(64):
                    if abs(d1) <= 0.5 * l1:
                        break
                    sgn = 1.0 if d1 < 0.0 else -1.0
                    d1 += sgn * l1
                    d0 += sgn * xy
            if p0:
                for _ in range(64):
                    if abs(d0) <= 0.5 * l0:
                        break
                    d0 += (1.0 if d0 < 0.0 else -1.0) * l0
            vecs[0, 0, i] = float64(x[0, i]) + d0
            vecs[0, 1, i] = float64(x[1, i]) + d1
            vecs[0, 2, i] = float64(x[2, i]) + d2
            return
        if p0:
            s = math.floor(d0 / l0 + 0.5)
            if s != 0.0:
                vecs[0, 0, i] = float64(x[0, i]) + (d0 - s * l0)
        if p1:
            s = math.floor(d1 / l1 + 0.5)
            if s != 0.0:
                vecs[0, 1, i] = float64(x[1, i]) + (d1 - s * l1)
        if p2:
            s = math.floor(d2 / l2 + 0.5)
            if s != 0.0:
                vecs[0, 2, i] = float64(x[2, i]) + (d2 - s * l2)

    k = {"min_combine": min_combine, "min_reduce": min_reduce, "min_reduce_final": min_reduce_final,
         "min_reset_x0": min_reset_x0, "min_gather": min_gather, "min_scatter": min_scatter}
    _CACHE[prec.mode] = k
    return k


def min_gather(ctl, gate, order, n, nv, vecs, scratch):
    """scratch[:, :, k] = vecs[:, :, order[k]] when the reorder gate is open."""
    if ctl[gate] == 0:
        return
    k = cuda.grid(1)
    if k >= n:
        return
    a = order[k]
    for s in range(nv):
        for d in range(3):
            scratch[s, d, k] = vecs[s, d, a]


def min_scatter(ctl, gate, n, nv, scratch, vecs):
    if ctl[gate] == 0:
        return
    k = cuda.grid(1)
    if k >= n:
        return
    for s in range(nv):
        for d in range(3):
            vecs[s, d, k] = scratch[s, d, k]


def signatures(S1, S2, A2, I1, i64):
    from numba import types
    f64 = types.float64
    F1, F2, F3 = (types.Array(f64, nd, "C") for nd in (1, 2, 3))
    vec4 = (S2, S2, A2, F3)
    return {
        "min_combine": [(*vec4, I1, S1, i64, i64, f64, i64, f64, i64, i64)],
        "min_reduce": [(*vec4, i64, i64, *(i64,) * 9, F2)],
        "min_reduce_final": [(F2, i64, i64, i64, i64, i64, F1)],
        "min_reset_x0": [(S2, F3, i64, i64, i64, i64, i64, *(f64,) * 6)],
        "min_gather": [(I1, i64, I1, i64, i64, F3, F3)],
        "min_scatter": [(I1, i64, i64, i64, F3, F3)],
    }


_KIND = {DOT: K_DOT, ABSMAX: K_ABSMAX, SQMAX: K_ABSMAX, ATOM_SQMAX: K_ATOM_SQ}


class DeviceMinVectors:
    """HostMinVectors' interface on the cuda backend ``backend`` for ``sim``."""

    def __init__(self, backend, sim):
        self.be, self.sim = backend, sim
        nn = max(backend.n, 1)
        self.vecs = cuda.device_array((len(OWN), 3, nn), dtype=np.float64)
        self.partial = cuda.device_array((MAXOPS, REDUCE_BLOCKS), dtype=np.float64)
        self.out = cuda.device_array(MAXOPS, dtype=np.float64)
        self.scratch = None
        if backend.reorder_every > 0:
            self.scratch = cuda.device_array((len(OWN), 3, nn), dtype=np.float64)
        backend.reorder_followers.append(self.enqueue_permute)

    def _launch(self, name, nblocks, *args):
        be = self.be
        be._launch(getattr(be.k, name), nblocks, *args)

    def _combine(self, dst, a, sa, b, sb, per_mass=0):
        be = self.be
        self._launch("min_combine", blocks(be.n), be.x, be.v, be.f, self.vecs, be.types, be.mass, be.n,
                     SOURCE[dst], float(a), SOURCE[sa], float(b), SOURCE[sb], int(per_mass))

    # --- updates --------------------------------------------------------------------------------
    def copy(self, dst, src):
        self._combine(dst, 0.0, src, 1.0, src)

    def lincomb(self, dst, a, sa, b, sb):
        self._combine(dst, a, sa, b, sb)

    def force_step(self, dt, accumulate):
        self._combine("v", 1.0 if accumulate else 0.0, "v", dt * self.sim.units.ftm2v, "f", per_mass=1)

    def zero(self, name):
        self._combine(name, 0.0, name, 0.0, name)

    # --- reductions -------------------------------------------------------------------------------
    def _reduce(self, ops):
        be = self.be
        nops = len(ops)
        assert 0 < nops <= MAXOPS
        args = []
        for kind, a, b in ops:
            args += [kind, SOURCE[a], SOURCE[b if b is not None else a]]
        args += [0, 0, 0] * (MAXOPS - nops)
        nb = min(REDUCE_BLOCKS, blocks(be.n))
        self._launch("min_reduce", nb, be.x, be.v, be.f, self.vecs, be.n, nops, *args, self.partial)
        self._launch("min_reduce_final", 1, self.partial, nb, nops, args[0], args[3], args[6], self.out)
        return [float(v) for v in self.out.copy_to_host()[:nops]]

    def reduce(self, *ops):
        vals = self._reduce([(_KIND[k], a, b) for k, a, b in ops])
        # max a^2 is (max |a|)^2 exactly: squaring is monotonic and correctly rounded
        return [v * v if k == SQMAX else v for (k, _, _), v in zip(ops, vals)]

    def moved(self, trigger) -> bool:
        if self.be.n == 0:
            return False
        return self._reduce([(K_ATOM_DIFF, "x", "xhold")])[0] > trigger

    # --- neighbour rebuilds -----------------------------------------------------------------------
    def begin_rebuild(self):
        """Nothing: a reordering build permutes the vectors on the device (enqueue_permute)."""

    def end_rebuild(self):
        st = self.sim.state
        if self.be.box_change:  # a new grid for the changed box, as a sync would make it
            self.be.sync_control(st)

    def after_evaluation(self):
        if self.be.box_change:
            self.be.sync_control(self.sim.state)

    def enqueue_permute(self, gate, order):
        """At a build, before its reorder: vecs follow the permutation ``order`` (cell_atoms)
        when the reorder gate ``gate`` opens."""
        if self.scratch is None:
            return
        be, nv = self.be, len(OWN)
        self._launch("min_gather", blocks(be.n), be.ctl, gate, order, be.n, nv, self.vecs, self.scratch)
        self._launch("min_scatter", blocks(be.n), be.ctl, gate, be.n, nv, self.scratch, self.vecs)

    def reset_x0(self, box):
        be = self.be
        per = box.image_periodic if box.triclinic else box.periodic
        L = box.lengths
        self._launch("min_reset_x0", blocks(be.n), be.x, self.vecs, be.n, int(bool(box.triclinic)),
                     *(int(bool(p)) for p in per), *(float(v) for v in L),
                     float(box.yz), float(box.xz), float(box.xy))

    def host(self, name) -> np.ndarray:
        """A host copy (N x 3, float64) of ``name`` (tests and diagnostics only)."""
        be, n = self.be, self.be.n
        if name in OWN:
            return np.ascontiguousarray(self.vecs[OWN.index(name)].copy_to_host()[:, :n].T)
        arr = {"x": be.x, "v": be.v, "f": be.f}[name].copy_to_host()[:, :n].T.astype(np.float64)
        return be._abs(arr) if name == "x" else arr

    def close(self):
        if self.enqueue_permute in self.be.reorder_followers:
            self.be.reorder_followers.remove(self.enqueue_permute)
