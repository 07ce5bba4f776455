"""Velocity Verlet (``fix nve``) as two fused kernels (issue item 9).

Only atoms whose group ``mask`` has ``bit`` move (bit 1 = group all).
``initial_integrate``: v += dt/2 f/m, x += dt v, and in the same pass the rebuild check
|x - xhold|^2 > (skin/2)^2, raising ``ctl[MOVED]`` (every writer stores 1, so the race is
benign). ``final_integrate``: v += dt/2 f/m; its thread 0 clears MOVED for the next step
(kernels on one stream run in order, so the clear lands before the next initial half).
``save_positions`` copies x to xhold at a build. Arithmetic as the cpu backend's
(dtfm = dtf / m, then v += dtfm f), in the storage precision; the force is converted to it
first. Layout: x, v, xhold (3, N) storage; f (3, N) accumulator; mass (T+1,) storage.

A thermostat's step (fix nvt) folds its velocity work into these passes, so it costs no
launch of its own: ``scaled_initial_integrate`` first scales v by the float64 factor
``sc[slot]`` (rounded to the storage dtype, as ``group_scale``) and then is
``initial_integrate``; ``final_integrate_mvv`` is ``final_integrate`` that also leaves each
block's float64 sum of m v.v over the group's moved atoms in ``partial[0, block]`` (one
atom per thread, a shared-memory tree: the order and bits of ``group_partial`` whenever
blocks(n) <= REDUCE_BLOCKS); reduce.py's ``reduce_program`` finishes the sum on one block.
"""
from numba import cuda, float64

from .block_tree import tree_sum
from .control import MOVED
from .precision import BLOCK

_CACHE = {}


def make_integrate_kernels(prec):
    if prec.mode in _CACHE:
        return _CACHE[prec.mode]
    S = prec.store

    def initial_integrate(ctl, x, v, f, types, mass, mask, bit, n, dtf, dtv, xhold, trigger_sq):
        i = cuda.grid(1)
        if i >= n or (mask[i] & bit) == 0:
            return
        dtfm = dtf / mass[types[i]]
        moved = S(0.0)
        for d in range(3):
            v[d, i] += dtfm * S(f[d, i])
            x[d, i] += dtv * v[d, i]
            dd = x[d, i] - xhold[d, i]
            moved += dd * dd
        if moved > trigger_sq:
            ctl[MOVED] = 1

    def final_integrate(ctl, v, f, types, mass, mask, bit, n, dtf):
        i = cuda.grid(1)
        if i == 0:
            ctl[MOVED] = 0
        if i >= n or (mask[i] & bit) == 0:
            return
        dtfm = dtf / mass[types[i]]
        for d in range(3):
            v[d, i] += dtfm * S(f[d, i])

    def save_positions(ctl, gate, x, n, xhold):
        if ctl[gate] == 0:
            return
        i = cuda.grid(1)
        if i < n:
            for d in range(3):
                xhold[d, i] = x[d, i]

    def kinetic_terms(v, types, mass, n, out):
        """m v^2 per atom (twice the kinetic energy) into row 0 of ``out`` for the reduction."""
        i = cuda.grid(1)
        if i < n:
            m = mass[types[i]]
            out[0, i] = m * (v[0, i] * v[0, i] + v[1, i] * v[1, i] + v[2, i] * v[2, i])

    def scaled_initial_integrate(ctl, x, v, f, types, mass, mask, bit, n, dtf, dtv, xhold, trigger_sq, sc, slot):
        i = cuda.grid(1)
        if i >= n or (mask[i] & bit) == 0:
            return
        fac = S(sc[slot])
        dtfm = dtf / mass[types[i]]
        moved = S(0.0)
        for d in range(3):
            v[d, i] *= fac
            v[d, i] += dtfm * S(f[d, i])
            x[d, i] += dtv * v[d, i]
            dd = x[d, i] - xhold[d, i]
            moved += dd * dd
        if moved > trigger_sq:
            ctl[MOVED] = 1

    def final_integrate_mvv(ctl, v, f, types, mass, mask, bit, n, dtf, partial):
        sh = cuda.shared.array(BLOCK, float64)
        t = cuda.threadIdx.x
        i = cuda.grid(1)
        if i == 0:
            ctl[MOVED] = 0
        term = 0.0
        if i < n and (mask[i] & bit) != 0:
            dtfm = dtf / mass[types[i]]
            for d in range(3):
                v[d, i] += dtfm * S(f[d, i])
            m = float64(mass[types[i]])
            vx, vy, vz = float64(v[0, i]), float64(v[1, i]), float64(v[2, i])
            term = m * (vx * vx + vy * vy + vz * vz)
        sh[t] = term
        tree_sum(sh, t)
        if t == 0:
            partial[0, cuda.blockIdx.x] = sh[0]

    out = {"initial_integrate": initial_integrate, "final_integrate": final_integrate,
           "save_positions": save_positions, "kinetic_terms": kinetic_terms,
           "scaled_initial_integrate": scaled_initial_integrate, "final_integrate_mvv": final_integrate_mvv}
    _CACHE[prec.mode] = out
    return out
