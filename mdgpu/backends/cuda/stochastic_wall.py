"""fix wall/reflect/stochastic on the device: one wall applied to the group's atoms in LAMMPS's
storage order, drawing from the RanMars stream as the host backends do
(mdgpu/wall_stochastic_math.py, whose per-atom body is bound in as inline device functions).

The stream is sequential and an atom draws only when it has crossed, so one thread walks the
atoms in stream order: ``slot_inverse`` (one thread per atom) turns the fix's atom id -> slot
table into slot -> device index (the device reorders storage, ids travel with the atoms), and
``reflect_serial`` (one thread) visits the slots in turn. Layout: x, v (3, N) storage dtype,
ids (N,) int64, slots (max id + 1,) int32 (-1: not in the group), inv (nslots,) int32,
mass (T+1,) float64, rng and p float64 (wall_stochastic_math: STATE_SIZE, PARAMS). The
arithmetic is float64 (positions read from and rounded back to the storage dtype); ``shift``
is the single-precision origin of the wall's dimension (0 in double).
"""
from numba import cuda, float64

from ...random_mars import mars_gaussian, mars_uniform
from ... import wall_stochastic_math as wsm
from .device_calls import with_device_calls

_CACHE = {}

wsm.reflect_one.device_calls = (mars_uniform, mars_gaussian, wsm._besselexp)


def make_stochastic_wall_kernels(prec):
    if prec.mode in _CACHE:
        return _CACHE[prec.mode]
    S = prec.store
    one = cuda.jit(device=True, inline=True)(with_device_calls(wsm.reflect_one))
    crossing = cuda.jit(device=True, inline=True)(wsm.crossing)
    error = wsm.ERROR

    def slot_inverse(ids, slots, n, inv):
        i = cuda.grid(1)
        if i < n:
            k = slots[ids[i]]
            if k >= 0:
                inv[k] = i

    def reflect_serial(x, v, types, mass, inv, nslots, rng, style, dim, side, p, shift):
        """One wall, slot by slot; an error code stops the walk and stays in rng[ERROR]."""
        if cuda.grid(1) != 0 or rng[error] != 0.0:
            return
        xi = cuda.local.array(3, float64)
        vi = cuda.local.array(3, float64)
        coord = p[0] - shift
        for k in range(nslots):
            i = inv[k]
            sign = crossing(float64(x[dim, i]), coord, side)
            if sign == 0:
                continue
            for d in range(3):
                xi[d] = float64(x[d, i])
                vi[d] = float64(v[d, i])
            code = one(xi, vi, p[1] / (mass[types[i]] * p[2]), rng, style, dim, sign, coord, p)
            for d in range(3):
                x[d, i] = S(xi[d])
                v[d, i] = S(vi[d])
            if code != 0:
                rng[error] = code
                return

    out = {"slot_inverse": slot_inverse, "reflect_serial": reflect_serial}
    _CACHE[prec.mode] = out
    return out


def signatures(S, S1, S2, I1, L1, i64):
    from numba import types
    F1 = types.Array(float64, 1, "C")
    return {
        "slot_inverse": [(L1, I1, i64, I1)],
        "reflect_serial": [(S2, S2, I1, F1, I1, i64, F1, i64, i64, i64, F1, float64)],
    }
