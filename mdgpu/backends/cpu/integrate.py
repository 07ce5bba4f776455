"""Velocity Verlet (``fix nve``) half steps and the neighbour-list displacement check.
Layout: x, v, f (n, 3) float64; types int32, 1-based into per-type mass."""
import numpy as np
from numba import njit, prange
from numba.extending import register_jitable


# One atom's half steps, shared by the all-atom and group kernels (inlined into their parfor
# bodies; plain module-level functions, so the kernels' on-disk cache stays valid).
@register_jitable(inline="always")
def kick(v, f, i, dtfm):
    v[i, 0] += dtfm * f[i, 0]
    v[i, 1] += dtfm * f[i, 1]
    v[i, 2] += dtfm * f[i, 2]


@register_jitable(inline="always")
def kick_drift(x, v, f, i, dtfm, dtv):
    kick(v, f, i, dtfm)
    x[i, 0] += dtv * v[i, 0]
    x[i, 1] += dtv * v[i, 1]
    x[i, 2] += dtv * v[i, 2]


@njit(parallel=True, cache=True)
def nve_initial(x, v, f, types, mass, dtf, dtv):
    for i in prange(x.shape[0]):
        kick_drift(x, v, f, i, dtf / mass[types[i]], dtv)


@njit(parallel=True, cache=True)
def nve_final(v, f, types, mass, dtf):
    for i in prange(v.shape[0]):
        kick(v, f, i, dtf / mass[types[i]])


@njit(parallel=True, cache=True)
def count_moved(x, xhold, triggersq):
    """Number of atoms displaced by more than sqrt(triggersq) since the last build."""
    n = 0
    for i in prange(x.shape[0]):
        dx = x[i, 0] - xhold[i, 0]
        dy = x[i, 1] - xhold[i, 1]
        dz = x[i, 2] - xhold[i, 2]
        if dx * dx + dy * dy + dz * dz > triggersq:
            n += 1
    return n


@njit(parallel=True, cache=True)
def nve_initial_group(x, v, f, types, mass, dtf, dtv, mask, bit):
    for i in prange(x.shape[0]):
        if mask[i] & bit:
            kick_drift(x, v, f, i, dtf / mass[types[i]], dtv)


@njit(parallel=True, cache=True)
def nve_final_group(v, f, types, mass, dtf, mask, bit):
    for i in prange(v.shape[0]):
        if mask[i] & bit:
            kick(v, f, i, dtf / mass[types[i]])


@njit(parallel=True, cache=True)
def nve_initial32(x, v, f, types, mass32, dtf, dtv, o):
    """single: velocity Verlet first half in float32. v keeps float32 values; x is a float32
    offset from the origin ``o`` (float64, the box's lower corner at set-up), kept in the
    State's float64 array as o + offset: the float32 spacing follows the box's size, not
    where the box sits, and every absolute reader of state.x sees ordinary positions."""
    for i in prange(x.shape[0]):
        dtfm = dtf / mass32[types[i]]
        for d in range(3):
            vi = np.float32(v[i, d]) + dtfm * np.float32(f[i, d])
            v[i, d] = vi
            x[i, d] = o[d] + np.float64(np.float32(x[i, d] - o[d]) + dtv * vi)


@njit(parallel=True, cache=True)
def nve_final32(v, f, types, mass32, dtf):
    for i in prange(v.shape[0]):
        dtfm = dtf / mass32[types[i]]
        for d in range(3):
            v[i, d] = np.float32(v[i, d]) + dtfm * np.float32(f[i, d])
