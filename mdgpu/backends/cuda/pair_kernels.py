"""Pair forces from the full list, or straight from the cells, for any pair style's evaluator.

``make_pair_kernels(prec, evaluate, params)`` builds the kernels of one style and precision:
the style's ``evaluate(rsq, p, one) -> (f/r, energy)`` (a plain Python function, compiled
here as an inlined device function) and ``params(coeff, ti, tj) -> p``; the drivers own the
cutoff test and the sums.

One thread per atom i sums the force of all its neighbours on itself (Newton off: every pair
is computed twice, once from each end, and nothing is written to j). Energy and virial are
computed only by the ``ev`` variants, as per-atom halves (each pair is seen from both ends)
in ``evatom`` (7, N): row 0 energy, rows 1-6 virial xx yy zz xy xz yz, later summed on the
device by ``reduce.py``.

Precision (``precision.py``): the separation is formed in the storage precision
(xi - (xj + shift), the cpu backend's ghost arithmetic), rounded to the pair precision, the
pair terms computed there, and products converted to the accumulator precision before they
are added. ONE and HALF are bound per mode as numpy scalars, so no float64 literal leaks into
a float32 path.
Layout: x (3, N) storage, f (3, N) accumulator, coeff (T+1, T+1, ncoeff) and cutsq (T+1, T+1)
pair dtype; sizes and the cell grid come in the int64 geometry record ``geom`` (records.py).
"""
import math
import types

from numba import cuda

from . import records as R
from .control import NONFINITE

from .stencil import decompose, stencil_axis

_CACHE = {}

# Evaluators call np.sqrt / np.sin / ... so that they run on numpy arrays too; numba.cuda
# does not lower those numpy ufuncs here, so on the device the name np resolves to this
# module of the math functions (scalar libdevice calls, in the argument's precision).
DEVICE_NP = types.ModuleType("device_np")
for _name in ("sqrt", "sin", "cos", "exp", "log", "tanh", "fabs"):
    setattr(DEVICE_NP, _name, getattr(math, _name))
DEVICE_NP.abs = math.fabs


def device_version(fn):
    """The same code as ``fn`` with np bound to :data:`DEVICE_NP`, for cuda.jit."""
    g = dict(fn.__globals__)
    g["np"] = DEVICE_NP
    out = types.FunctionType(fn.__code__, g, fn.__name__, fn.__defaults__, fn.__closure__)
    out.__qualname__ = fn.__qualname__
    return out


def make_pair_kernels(prec, evaluate, params):
    """Kernels pair_list[_ev], pair_cells[_ev] of one style and precision mode (cached)."""
    key = (prec.mode, evaluate, params)
    if key in _CACHE:
        return _CACHE[key]
    P = prec.pair
    A = prec.acc
    ONE = P(1.0)
    HALF = A(0.5)
    ZERO = A(0.0)
    # inline: also lets compile_ptx type the calls without a GPU context
    pair_eval = cuda.jit(device=True, inline=True)(device_version(evaluate))
    pair_params = cuda.jit(device=True, inline=True)(params)

    def make_direct(ev):
        # inline: also lets compile_ptx type the call without a GPU context
        @cuda.jit(device=True, inline=True)
        def direct_atom(i, x, types, cell_of, cell_start, cell_atoms, ncx, ncy, ncz, rx, ry, rz, px, py, pz,
                        smax, shifts, coeff, cutsq):
            """Sum over the cell stencil without a list: (fx, fy, fz, e, w0..w5) of atom i."""
            cx, cy, cz = decompose(cell_of[i], ncx, ncy)
            xi = x[0, i]
            yi = x[1, i]
            zi = x[2, i]
            ti = types[i]
            B = 2 * smax + 1
            self_code = smax * (1 + B + B * B)
            fx = ZERO
            fy = ZERO
            fz = ZERO
            e = ZERO
            w0 = ZERO
            w1 = ZERO
            w2 = ZERO
            w3 = ZERO
            w4 = ZERO
            w5 = ZERO
            for oz in range(-rz, rz + 1):
                wz, sz, okz = stencil_axis(cz, oz, ncz, pz)
                if not okz:
                    continue
                for oy in range(-ry, ry + 1):
                    wy, sy, oky = stencil_axis(cy, oy, ncy, py)
                    if not oky:
                        continue
                    for ox in range(-rx, rx + 1):
                        wx, sx, okx = stencil_axis(cx, ox, ncx, px)
                        if not okx:
                            continue
                        code = (sx + smax) + B * ((sy + smax) + B * (sz + smax))
                        w = (wz * ncy + wy) * ncx + wx
                        shx = shifts[0, code]
                        shy = shifts[1, code]
                        shz = shifts[2, code]
                        for k in range(cell_start[w], cell_start[w + 1]):
                            j = cell_atoms[k]
                            if j == i and code == self_code:
                                continue
                            delx = P(xi - (x[0, j] + shx))
                            dely = P(yi - (x[1, j] + shy))
                            delz = P(zi - (x[2, j] + shz))
                            rsq = delx * delx + dely * dely + delz * delz
                            tj = types[j]
                            if rsq < cutsq[ti, tj]:
                                fpair, ep = pair_eval(rsq, pair_params(coeff, ti, tj), ONE)
                                fx += A(delx * fpair)
                                fy += A(dely * fpair)
                                fz += A(delz * fpair)
                                if ev:
                                    e += A(ep)
                                    w0 += A(delx * delx * fpair)
                                    w1 += A(dely * dely * fpair)
                                    w2 += A(delz * delz * fpair)
                                    w3 += A(delx * dely * fpair)
                                    w4 += A(delx * delz * fpair)
                                    w5 += A(dely * delz * fpair)
            return fx, fy, fz, e, w0, w1, w2, w3, w4, w5

        return direct_atom

    direct = {ev: make_direct(ev) for ev in (False, True)}

    def make_list_kernel(ev):
        direct_atom = direct[ev]

        def pair_list(ctl, x, types, geom, nbr, count, shifts, coeff, cutsq, cell_of, cell_start, cell_atoms,
                      f, evatom):
            i = cuda.grid(1)
            n = geom[R.N]
            if i >= n:
                return
            stride = geom[R.STRIDE]
            bits = geom[R.BITS]
            ncx = geom[R.NCX]
            ncy = geom[R.NCY]
            ncz = geom[R.NCZ]
            rx = geom[R.RX]
            ry = geom[R.RY]
            rz = geom[R.RZ]
            px = geom[R.PX]
            py = geom[R.PY]
            pz = geom[R.PZ]
            smax = geom[R.SMAX]
            m = count[i]
            if m > stride:
                # Overflowed row (the host has not grown the list yet): take the cells.
                fx, fy, fz, e, w0, w1, w2, w3, w4, w5 = direct_atom(
                    i, x, types, cell_of, cell_start, cell_atoms, ncx, ncy, ncz, rx, ry, rz, px, py, pz,
                    smax, shifts, coeff, cutsq)
            else:
                xi = x[0, i]
                yi = x[1, i]
                zi = x[2, i]
                ti = types[i]
                mask = (1 << bits) - 1
                fx = ZERO
                fy = ZERO
                fz = ZERO
                e = ZERO
                w0 = ZERO
                w1 = ZERO
                w2 = ZERO
                w3 = ZERO
                w4 = ZERO
                w5 = ZERO
                for k in range(m):
                    entry = nbr[k, i]
                    j = entry >> bits
                    code = entry & mask
                    delx = P(xi - (x[0, j] + shifts[0, code]))
                    dely = P(yi - (x[1, j] + shifts[1, code]))
                    delz = P(zi - (x[2, j] + shifts[2, code]))
                    rsq = delx * delx + dely * dely + delz * delz
                    tj = types[j]
                    if rsq < cutsq[ti, tj]:
                        fpair, ep = pair_eval(rsq, pair_params(coeff, ti, tj), ONE)
                        fx += A(delx * fpair)
                        fy += A(dely * fpair)
                        fz += A(delz * fpair)
                        if ev:
                            e += A(ep)
                            w0 += A(delx * delx * fpair)
                            w1 += A(dely * dely * fpair)
                            w2 += A(delz * delz * fpair)
                            w3 += A(delx * dely * fpair)
                            w4 += A(delx * delz * fpair)
                            w5 += A(dely * delz * fpair)
            f[0, i] = fx
            f[1, i] = fy
            f[2, i] = fz
            probe = fx + fy + fz + x[0, i] + x[1, i] + x[2, i]
            if math.isnan(probe) or math.isinf(probe):
                ctl[NONFINITE] = 1  # sticky; read back on the next energy step or sync
            if ev:
                evatom[0, i] = HALF * e
                evatom[1, i] = HALF * w0
                evatom[2, i] = HALF * w1
                evatom[3, i] = HALF * w2
                evatom[4, i] = HALF * w3
                evatom[5, i] = HALF * w4
                evatom[6, i] = HALF * w5

        pair_list.__name__ = "pair_list_ev" if ev else "pair_list"
        return pair_list

    def make_cell_kernel(ev):
        direct_atom = direct[ev]

        def pair_cells(ctl, x, types, geom, shifts, coeff, cutsq, cell_of, cell_start, cell_atoms, f, evatom):
            i = cuda.grid(1)
            n = geom[R.N]
            if i >= n:
                return
            ncx = geom[R.NCX]
            ncy = geom[R.NCY]
            ncz = geom[R.NCZ]
            rx = geom[R.RX]
            ry = geom[R.RY]
            rz = geom[R.RZ]
            px = geom[R.PX]
            py = geom[R.PY]
            pz = geom[R.PZ]
            smax = geom[R.SMAX]
            fx, fy, fz, e, w0, w1, w2, w3, w4, w5 = direct_atom(
                i, x, types, cell_of, cell_start, cell_atoms, ncx, ncy, ncz, rx, ry, rz, px, py, pz,
                smax, shifts, coeff, cutsq)
            f[0, i] = fx
            f[1, i] = fy
            f[2, i] = fz
            probe = fx + fy + fz + x[0, i] + x[1, i] + x[2, i]
            if math.isnan(probe) or math.isinf(probe):
                ctl[NONFINITE] = 1  # sticky; read back on the next energy step or sync
            if ev:
                evatom[0, i] = HALF * e
                evatom[1, i] = HALF * w0
                evatom[2, i] = HALF * w1
                evatom[3, i] = HALF * w2
                evatom[4, i] = HALF * w3
                evatom[5, i] = HALF * w4
                evatom[6, i] = HALF * w5

        pair_cells.__name__ = "pair_cells_ev" if ev else "pair_cells"
        return pair_cells

    out = {
        "pair_list": make_list_kernel(False), "pair_list_ev": make_list_kernel(True),
        "pair_cells": make_cell_kernel(False), "pair_cells_ev": make_cell_kernel(True),
    }
    _CACHE[key] = out
    return out
