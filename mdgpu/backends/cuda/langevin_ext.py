"""fix langevin's tally and gjf kernels (Backend.group_langevin_* documents the primitives; the
host twin is backends/host_langevin.py, whose arithmetic order these keep).

Layout as ``precision.py``: v, f (3, N) in the storage dtype; types, mask (N,) int32; ids (N,)
int64; mass (ntypes + 1) storage dtype. The per-id tables lv, franprev, flangevin are float64
(3 id + d), ``rows`` (3, N) float64 per-atom terms for the group sums (rows_partial of
groups.py, then one block), ``esc`` the float64 tally scalars (host_langevin's layout).
Precision: the per-atom formulas are evaluated in float64 from the stored values and rounded
once to the storage dtype; sums accumulate in float64 in a fixed order.
"""
import numpy as np
from numba import cuda, float64

from ...errors import NotSupportedError
from ...random_mars import gaussian_fill, mars_gaussian, mars_uniform
from ..host_langevin import ENERGY, ONESTEP, ONESTEP0, PENDING
from .device_calls import with_device_calls
from .groups import _tree
from .precision import BLOCK, blocks
from .reduce import REDUCE_BLOCKS
from ...random_mars import STATE_SIZE

# the tally kernel's modes (host_langevin.langevin_end's "step", "reset", "setup")
STEP, RESET, SETUP = 0, 1, 2
MODES = {"step": STEP, "reset": RESET, "setup": SETUP}
_CACHE = {}

gaussian_fill.device_calls = (mars_uniform, mars_gaussian)
_gauss_device = cuda.jit(device=True, inline=True)(with_device_calls(gaussian_fill))
_tree_device = cuda.jit(device=True, inline=True)(_tree)


def langevin_gauss_draw(rng, save, out, count):
    """One thread draws ``count`` RanMars gaussians in sequence (the stream is sequential)."""
    if cuda.grid(1) == 0:
        _gauss_device(rng, save, out, count)


def langevin_tally_final(partial, nb, esc, dt, mode, gjf):
    """One block: the step's sum flangevin . v from partial[0, 0:nb] into the tally scalars."""
    sh = cuda.shared.array((1, BLOCK), float64)
    t = cuda.threadIdx.x
    a = 0.0
    for k in range(t, nb, BLOCK):
        a += partial[0, k]
    sh[0, t] = a
    _tree_device(sh, t, 1)
    if t == 0:
        s = sh[0, 0]
        if mode == SETUP:
            esc[ONESTEP0] = s
            esc[PENDING] = (-0.5 if gjf != 0 else 0.5) * s * dt
        else:
            esc[ONESTEP] = s
            esc[ENERGY] = (esc[PENDING] if mode == RESET else esc[ENERGY]) + s * dt


def make_langevin_kernels(prec):
    if prec.mode in _CACHE:
        return _CACHE[prec.mode]
    S = prec.store

    def langevin_gjf_setup(v, f, types, mass, ids, mask, bit, n, lv, dtf, gjfa, gjfsib, after):
        """Before: v = (v - dtf/m f) / (gjfa gjfsib^2); after: v += dtf/m f, lv[id] = v."""
        i = cuda.grid(1)
        if i >= n or (mask[i] & bit) == 0:
            return
        dtfm = dtf / float64(mass[types[i]])
        b = 3 * ids[i]
        for d in range(3):
            if after != 0:
                v[d, i] = S(float64(v[d, i]) + dtfm * float64(f[d, i]))
                lv[b + d] = float64(v[d, i])
            else:
                w = float64(v[d, i]) - dtfm * float64(f[d, i])
                v[d, i] = S(w / (gjfa * gjfsib * gjfsib))

    def langevin_gjf_start(v, f, ids, mask, bit, n, lv, gjfa):
        """gjf's initial_integrate: f /= gjfa, v = lv[id]."""
        i = cuda.grid(1)
        if i >= n or (mask[i] & bit) == 0:
            return
        b = 3 * ids[i]
        for d in range(3):
            f[d, i] = S(float64(f[d, i]) / gjfa)
            v[d, i] = S(lv[b + d])

    def langevin_ext_forces(v, f, types, ids, n, slots, rnd, g1, g2, tsqrt, gjf, gjfa, gjfsib, lv, franprev,
                            flang, keep, rows):
        """Plain (gjf 0: uniforms) or GJF (gaussians) thermostat force of the atoms in the
        stream; rows[d, i] = the random part the mean of ``zero yes`` is taken of."""
        i = cuda.grid(1)
        if i >= n:
            return
        k = slots[ids[i]]
        if k < 0:
            for d in range(3):
                rows[d, i] = 0.0
            return
        t = types[i]
        gamma1 = g1[t]
        gamma2 = g2[t] * tsqrt
        b = 3 * ids[i]
        for d in range(3):
            vd = float64(v[d, i])
            fdrag = gamma1 * vd
            if gjf != 0:
                fnew = gamma2 * rnd[3 * k + d]
                lvd = gjfsib * vd
                lv[b + d] = lvd
                fr = 0.5 * (fnew + franprev[b + d]) * gjfa
                franprev[b + d] = fnew
                f[d, i] = S(float64(f[d, i]) * gjfa + (fdrag * gjfa + fr))
                fl = gamma1 * lvd / gjfsib / gjfsib + (2 * fr / gjfa - fnew) / gjfsib
            else:
                fr = gamma2 * (rnd[3 * k + d] - 0.5)
                f[d, i] = S(float64(f[d, i]) + (fdrag + fr))
                fl = fdrag + fr
            rows[d, i] = fr
            if keep != 0:
                flang[b + d] = fl

    def langevin_zero_shift(f, ids, mask, bit, n, flang, keep, sums):
        """f (and flangevin when kept) += sums[0:3] (minus the mean random force)."""
        i = cuda.grid(1)
        if i >= n or (mask[i] & bit) == 0:
            return
        b = 3 * ids[i]
        for d in range(3):
            f[d, i] = S(float64(f[d, i]) + sums[d])
            if keep != 0:
                flang[b + d] = flang[b + d] + sums[d]

    def langevin_end_atoms(v, f, types, mass, ids, mask, bit, n, lv, franprev, flang, tally, gjf, vfull, swap, dt,
                           dtf, t_period, gjfa, gjfsib, rows):
        """rows[0, i] = flangevin . v (lv with gjf) when tallied; gjf with ``swap``: v = lv
        (vhalf) or the vfull estimate, lv = the old v."""
        i = cuda.grid(1)
        if i >= n:
            return
        rows[0, i] = 0.0
        if (mask[i] & bit) == 0:
            return
        b = 3 * ids[i]
        if tally != 0:
            if gjf != 0:
                w0, w1, w2 = lv[b], lv[b + 1], lv[b + 2]
            else:
                w0, w1, w2 = float64(v[0, i]), float64(v[1, i]), float64(v[2, i])
            rows[0, i] = (flang[b] * w0 + flang[b + 1] * w1) + flang[b + 2] * w2
        if gjf == 0 or swap == 0:
            return
        dtfm = dtf / float64(mass[types[i]])
        for d in range(3):
            vd = float64(v[d, i])
            old = lv[b + d]
            if vfull != 0:
                new = (0.5 * gjfsib * gjfsib * (vd + dtfm * float64(f[d, i]) / gjfa)
                       + dtfm * 0.5 * (gjfsib * flang[b + d] - franprev[b + d])
                       + (gjfsib * gjfa * 0.5 + dt * 0.25 / t_period / gjfsib) * old)
            else:
                new = old
            lv[b + d] = vd
            v[d, i] = S(new)

    out = {"langevin_gjf_setup": langevin_gjf_setup, "langevin_gjf_start": langevin_gjf_start,
           "langevin_ext_forces": langevin_ext_forces, "langevin_zero_shift": langevin_zero_shift,
           "langevin_end_atoms": langevin_end_atoms, "langevin_gauss_draw": langevin_gauss_draw,
           "langevin_tally_final": langevin_tally_final}
    _CACHE[prec.mode] = out
    return out


def signatures(S, S1, S2, I1, L1, i64):
    from numba import types
    f64 = types.float64
    F1, F2 = types.Array(f64, 1, "C"), types.Array(f64, 2, "C")
    return {
        "langevin_gjf_setup": [(S2, S2, I1, S1, L1, I1, i64, i64, F1, f64, f64, f64, i64)],
        "langevin_gjf_start": [(S2, S2, L1, I1, i64, i64, F1, f64)],
        "langevin_ext_forces": [(S2, S2, I1, L1, i64, I1, F1, F1, F1, f64, i64, f64, f64, F1, F1, F1, i64, F2)],
        "langevin_zero_shift": [(S2, L1, I1, i64, i64, F1, i64, F1)],
        "langevin_end_atoms": [(S2, S2, I1, S1, L1, I1, i64, i64, F1, F1, F1, i64, i64, i64, i64, f64, f64, f64,
                                f64, f64, F2)],
        "langevin_gauss_draw": [(F1, i64, F1, i64)],
        "langevin_tally_final": [(F2, i64, F1, f64, i64, i64)],
    }


def rows_for(n, old):
    """The (3, n) float64 rows array, reused while large enough."""
    if old is None or old.shape[1] < max(n, 1):
        return cuda.device_array((3, max(n, 1)), dtype=np.float64)
    return old


class LangevinDeviceOps:
    """The CUDABackend's fix langevin tally/gjf primitives (host version: host_langevin.py).
    Launches: gjf set-up 1 each side; gjf start 1; forces 2 (+3 with zero yes); end 1 (+2
    tallied). The random buffer ``_rnd`` is the plain path's (group_langevin)."""

    def group_langevin_gjf_setup(self, state, bit, lv, dtf, gjfa, gjfsib, after):
        self._launch(self.k.langevin_gjf_setup, blocks(self.n), self.v, self.f, self.types, self.mass, self.ids,
                     self.mask, int(bit), self.n, lv.data, float(dtf), float(gjfa), float(gjfsib), int(bool(after)))

    def group_langevin_gjf_start(self, state, bit, lv, gjfa):
        self._launch(self.k.langevin_gjf_start, blocks(self.n), self.v, self.f, self.ids, self.mask, int(bit),
                     self.n, lv.data, float(gjfa))

    def group_langevin_ext(self, state, bit, rng, slots, nslots, gfactor1, gfactor2, tsqrt, zero, gjf, tables,
                           keep_flangevin, bias=None):
        """2 launches (draw, forces), 3 more with zero yes (rows_partial, group_final, shift)."""
        if bias is not None:  # no biased variant of langevin_ext_forces yet
            raise NotSupportedError("fix langevin tally with a temperature compute that has a velocity bias is "
                                    "not supported by mdgpu on the cuda backend")
        if self._rnd is None or self._rnd.shape[0] < 3 * max(nslots, 1):
            self._rnd = cuda.device_array(3 * max(nslots, 1), dtype=np.float64)
        self._lgv_rows = rows_for(self.n, getattr(self, "_lgv_rows", None))
        if gjf is None:
            self._launch(self.k.ranmars_draw, 1, rng.data, self._rnd, 3 * nslots)
        else:
            self._launch(self.k.langevin_gauss_draw, 1, rng.data, STATE_SIZE, self._rnd, 3 * nslots)
        gjfa, gjfsib = gjf if gjf is not None else (1.0, 1.0)
        lv, franprev, flang = (t.data for t in tables)
        keep = int(bool(keep_flangevin))
        self._launch(self.k.langevin_ext_forces, blocks(self.n), self.v, self.f, self.types, self.ids, self.n,
                     slots.data, self._rnd, gfactor1.data, gfactor2.data, float(tsqrt), int(gjf is not None),
                     float(gjfa), float(gjfsib), lv, franprev, flang, keep, self._lgv_rows)
        if zero and nslots:
            if getattr(self, "_lgv_sums", None) is None:
                self._lgv_sums = cuda.device_array(3, dtype=np.float64)
            nb = min(REDUCE_BLOCKS, blocks(self.n))
            self._launch(self.k.rows_partial, nb, self._lgv_rows, 3, self.n, self.group_partials)
            self._launch(self.k.group_final, 1, self.group_partials, 3, nb, -1.0 / nslots, self._lgv_sums, 0)
            self._launch(self.k.langevin_zero_shift, blocks(self.n), self.f, self.ids, self.mask, int(bit), self.n,
                         flang, keep, self._lgv_sums)

    def group_langevin_end(self, state, bit, tables, esc, tally, gjf, vfull, dt, dtf, t_period, mode):
        """1 launch, 2 more when tallied (rows_partial, the tally's one block)."""
        self._lgv_rows = rows_for(self.n, getattr(self, "_lgv_rows", None))
        gjfa, gjfsib = gjf if gjf is not None else (1.0, 1.0)
        lv, franprev, flang = (t.data for t in tables)
        swap = int(gjf is not None and mode != "setup")
        self._launch(self.k.langevin_end_atoms, blocks(self.n), self.v, self.f, self.types, self.mass, self.ids,
                     self.mask, int(bit), self.n, lv, franprev, flang, int(bool(tally)), int(gjf is not None),
                     int(bool(vfull)), swap, float(dt), float(dtf), float(t_period), float(gjfa), float(gjfsib),
                     self._lgv_rows)
        if tally:
            nb = min(REDUCE_BLOCKS, blocks(self.n))
            self._launch(self.k.rows_partial, nb, self._lgv_rows, 1, self.n, self.group_partials)
            self._launch(self.k.langevin_tally_final, 1, self.group_partials, nb, esc.data, float(dt),
                         MODES[mode], int(gjf is not None))
