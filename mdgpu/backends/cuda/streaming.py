"""Velocity biases on the device: the streaming velocity of a deforming box (compute
temp/deform's thermal sums, its remove/scale/restore for a thermostat, fix nvt/sllod's
velocity update: LAMMPS's compute temp/deform, FixNVTSllod::nh_v_temp), and a per-atom bias
buffer (temp/deform, temp/partial, temp/com) that fix langevin removes from v before its
drag and random force (LAMMPS's FixLangevin with a biased temperature compute).

The bias of an atom is b = h_rate lamda + h_ratelo with lamda = h_inv (x - lo), in the host
formula's order (compute/temp_deform.py streaming_velocity). The rates are fix deform's
host float64 values, passed as launch arguments (h_rate 6, h_ratelo 3); lo (device frame) and
h_inv are a (9,) float64 device array ``g`` that a one-thread kernel fills before each use,
from the host box's values (launch arguments) or, under a barostat on the device, from the
device box (the host box lags it between syncs), so nothing is copied per step.
Layout: x, v, f (3, N) storage dtype; mask (N,) int32; ids (N,) int64; ``bias`` (3, N)
float64 (every atom, not only a group's: LAMMPS's remove_bias(i) acts on any atom); ``partial`` (GROUP_ROWS, REDUCE_BLOCKS)
float64; ``sc`` a fix's float64 scalars. Sums in float64 (block-stride slices, a shared tree:
fixed order); per-atom updates in the storage dtype, the factor rounded to it.
"""
from numba import cuda, float64

from .groups import GROUP_ROWS
from .precision import BLOCK

THERMAL_MVV, THERMAL_TENSOR = 0, 1  # what deform_thermal_partial sums: sum m |u|^2, or m u_a u_b
_CACHE = {}


def make_streaming_kernels(prec):
    if prec.mode in _CACHE:
        return _CACHE[prec.mode]
    S = prec.store

    @cuda.jit(device=True, inline=True)
    def bias(x, i, g, r0, r1, r2, r3, r4, r5, q0, q1, q2):
        d0 = float64(x[0, i]) - g[0]
        d1 = float64(x[1, i]) - g[1]
        d2 = float64(x[2, i]) - g[2]
        l0 = g[3] * d0 + g[8] * d1 + g[7] * d2
        l1 = g[4] * d1 + g[6] * d2
        l2 = g[5] * d2
        return (r0 * l0 + r5 * l1 + r4 * l2 + q0, r1 * l1 + r3 * l2 + q1, r2 * l2 + q2)

    def deform_thermal_partial(what, x, v, types, mass, mask, bit, n, g,
                               r0, r1, r2, r3, r4, r5, q0, q1, q2, partial):
        """Block sums of the thermal velocity u = v - b of group ``bit``: sum m |u|^2 (what 0,
        one row) or the tensor sum m u_a u_b, xx yy zz xy xz yz (what 1, six rows)."""
        sh = cuda.shared.array((GROUP_ROWS, BLOCK), float64)
        acc = cuda.local.array(GROUP_ROWS, float64)
        t = cuda.threadIdx.x
        for r in range(GROUP_ROWS):
            acc[r] = 0.0
        for i in range(cuda.blockIdx.x * BLOCK + t, n, cuda.gridDim.x * BLOCK):
            if (mask[i] & bit) == 0:
                continue
            b0, b1, b2 = bias(x, i, g, r0, r1, r2, r3, r4, r5, q0, q1, q2)
            m = float64(mass[types[i]])
            u0 = float64(v[0, i]) - b0
            u1 = float64(v[1, i]) - b1
            u2 = float64(v[2, i]) - b2
            if what == 0:
                acc[0] += (u0 * u0 + u1 * u1 + u2 * u2) * m
            else:
                acc[0] += m * u0 * u0
                acc[1] += m * u1 * u1
                acc[2] += m * u2 * u2
                acc[3] += m * u0 * u1
                acc[4] += m * u0 * u2
                acc[5] += m * u1 * u2
        rows = 1 if what == 0 else 6
        for r in range(rows):
            sh[r, t] = acc[r]
        h = BLOCK // 2
        while h > 0:
            cuda.syncthreads()
            if t < h:
                for r in range(rows):
                    sh[r, t] += sh[r, t + h]
            h //= 2
        if t == 0:
            for r in range(rows):
                partial[r, cuda.blockIdx.x] = sh[r, 0]

    def sllod_scale(x, v, mask, bit, n, sc, slot, dthalf, psllod, g,
                    r0, r1, r2, r3, r4, r5, q0, q1, q2, k0, k1, k2, k3, k4, k5):
        """FixNVTSllod::nh_v_temp: w = v - b; w = w factor - dthalf (h_rate h_inv) u with
        u = v (psllod) or w; v = w + b. k: the shape product h_rate h_inv (h order)."""
        i = cuda.grid(1)
        if i >= n or (mask[i] & bit) == 0:
            return
        factor = sc[slot]
        b0, b1, b2 = bias(x, i, g, r0, r1, r2, r3, r4, r5, q0, q1, q2)
        v0 = float64(v[0, i])
        v1 = float64(v[1, i])
        v2 = float64(v[2, i])
        w0 = v0 - b0
        w1 = v1 - b1
        w2 = v2 - b2
        if psllod != 0:
            u0, u1, u2 = v0, v1, v2
        else:
            u0, u1, u2 = w0, w1, w2
        e0 = k0 * u0 + k5 * u1 + k4 * u2
        e1 = k1 * u1 + k3 * u2
        e2 = k2 * u2
        w0 = w0 * factor - dthalf * e0
        w1 = w1 * factor - dthalf * e1
        w2 = w2 * factor - dthalf * e2
        v[0, i] = S(w0 + b0)
        v[1, i] = S(w1 + b1)
        v[2, i] = S(w2 + b2)

    def deform_scale(x, v, mask, cbit, bit, n, sc, slot, g,
                     r0, r1, r2, r3, r4, r5, q0, q1, q2):
        """A thermostat's scale through compute temp/deform (group ``cbit``): v -= b over the
        compute's group, v *= sc[slot] over the fix's (``bit``), v += b over the compute's
        (LAMMPS's remove_bias_all, scale, restore_bias_all; b at the current x and box), in
        float64; a factor of exactly 1 leaves v untouched (temp/rescale with nothing due)."""
        i = cuda.grid(1)
        if i >= n:
            return
        factor = sc[slot]
        if factor == 1.0:
            return
        inc = (mask[i] & cbit) != 0
        inf = (mask[i] & bit) != 0
        if not (inc or inf):
            return
        w0 = float64(v[0, i])
        w1 = float64(v[1, i])
        w2 = float64(v[2, i])
        b0 = b1 = b2 = 0.0
        if inc:
            b0, b1, b2 = bias(x, i, g, r0, r1, r2, r3, r4, r5, q0, q1, q2)
            w0 -= b0
            w1 -= b1
            w2 -= b2
        if inf:
            w0 *= factor
            w1 *= factor
            w2 *= factor
        if inc:
            w0 += b0
            w1 += b1
            w2 += b2
        v[0, i] = S(w0)
        v[1, i] = S(w1)
        v[2, i] = S(w2)

    def bias_streaming(x, n, g, r0, r1, r2, r3, r4, r5, q0, q1, q2, out):
        """out = the streaming velocity of every atom (compute temp/deform's remove_bias)."""
        i = cuda.grid(1)
        if i >= n:
            return
        b0, b1, b2 = bias(x, i, g, r0, r1, r2, r3, r4, r5, q0, q1, q2)
        out[0, i] = b0
        out[1, i] = b1
        out[2, i] = b2

    def stream_geo_args(g, a0, a1, a2, j0, j1, j2, j3, j4, j5):
        """g = lo (device frame), h_inv of the host box (current there: no device barostat)."""
        if cuda.grid(1) != 0:
            return
        g[0] = a0
        g[1] = a1
        g[2] = a2
        g[3] = j0
        g[4] = j1
        g[5] = j2
        g[6] = j3
        g[7] = j4
        g[8] = j5

    def stream_geo_box(g, lo, L, hinv, tri):
        """g = lo, h_inv of the device box (a barostat's: the host box lags it between
        syncs); orthogonal: h_inv = 1 / L as Box.h_inv."""
        if cuda.grid(1) != 0:
            return
        for d in range(3):
            g[d] = float64(lo[d])
        if tri != 0:
            for k in range(6):
                g[3 + k] = float64(hinv[k])
        else:
            for d in range(3):
                g[3 + d] = 1.0 / float64(L[d])
                g[6 + d] = 0.0

    def bias_components(v, n, k0, k1, k2, out):
        """out = the components of v with k_d != 0, zero for the others (temp/partial's
        remove_bias: the unflagged components)."""
        i = cuda.grid(1)
        if i >= n:
            return
        out[0, i] = float64(v[0, i]) if k0 != 0 else 0.0
        out[1, i] = float64(v[1, i]) if k1 != 0 else 0.0
        out[2, i] = float64(v[2, i]) if k2 != 0 else 0.0

    def bias_uniform(n, sc, slot, out):
        """out = sc[slot:slot+3] for every atom (temp/com's remove_bias: the group's vcm)."""
        i = cuda.grid(1)
        if i >= n:
            return
        for d in range(3):
            out[d, i] = sc[slot + d]

    def langevin_bias_forces(v, f, types, ids, n, slots, rnd, g1, g2, tsqrt, fran, b):
        """groups.langevin_forces with a velocity bias b (LAMMPS's FixLangevin, BIAS): u = v - b
        (float64), f += gfactor1 u + fran with fran of a component where u == 0 set to 0
        (computes that mask atoms by a zero thermal velocity), then v = u + b as LAMMPS's
        restore_bias writes it back."""
        i = cuda.grid(1)
        if i >= n:
            return
        k = slots[ids[i]]
        if k < 0:
            for d in range(3):
                fran[d, i] = 0.0
            return
        t = types[i]
        gamma1 = g1[t]
        gamma2 = g2[t] * tsqrt
        for d in range(3):
            fr = gamma2 * (rnd[3 * k + d] - 0.5)
            u = float64(v[d, i]) - b[d, i]
            if u == 0.0:
                fr = 0.0
            f[d, i] = S(float64(f[d, i]) + (gamma1 * u + fr))
            v[d, i] = S(u + b[d, i])
            fran[d, i] = fr

    _CACHE[prec.mode] = {"deform_thermal_partial": deform_thermal_partial, "sllod_scale": sllod_scale,
                         "deform_scale": deform_scale, "bias_streaming": bias_streaming,
                         "stream_geo_args": stream_geo_args, "stream_geo_box": stream_geo_box,
                         "bias_components": bias_components, "bias_uniform": bias_uniform,
                         "langevin_bias_forces": langevin_bias_forces}
    return _CACHE[prec.mode]


def signatures(S1, S2, I1, i64):
    from numba import types
    f64 = types.float64
    F1, F2 = types.Array(f64, 1, "C"), types.Array(f64, 2, "C")
    L1 = types.Array(types.int64, 1, "C")
    geo = (F1, *(f64,) * 9)  # lo + h_inv on the device (stream_geo_*), h_rate, h_ratelo
    return {"deform_thermal_partial": [(i64, S2, S2, I1, S1, I1, i64, i64, *geo, F2)],
            "sllod_scale": [(S2, S2, I1, i64, i64, F1, i64, f64, i64, *geo, *(f64,) * 6)],
            "deform_scale": [(S2, S2, I1, i64, i64, i64, F1, i64, *geo)],
            "bias_streaming": [(S2, i64, *geo, F2)],
            "stream_geo_args": [(F1, *(f64,) * 9)],
            "stream_geo_box": [(F1, S1, S1, S1, i64)],
            "bias_components": [(S2, i64, i64, i64, i64, F2)],
            "bias_uniform": [(i64, F1, i64, F2)],
            "langevin_bias_forces": [(S2, S2, I1, L1, i64, I1, F1, F1, F1, f64, F2, F2)]}
