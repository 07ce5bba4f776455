"""One stochastic reflecting wall (fix wall/reflect/stochastic) applied to host arrays.

An atom of the group found past the wall is moved back along its path to the wall, given a
new velocity drawn for the wall's model, and moved on from the wall for the rest of that
path's time. The draws come from one RanMars stream in the order ``order`` lists the atoms
(LAMMPS's storage order), so which numbers an atom gets depends on every atom before it:
the loop is serial by nature. Layout: x, v (N x 3, float64, distance / velocity units).

Models (``style``): 0 diffusive (tangential gaussians about the wall velocity, a Rayleigh
normal speed), 1 maxwell (one uniform per atom picks per direction diffusive or specular
against the accommodation coefficient), 2 ccl (Cercignani-Lampis: tangential gaussians about
the partly kept velocity, a Bessel-exponential normal velocity).

The function is plain Python over numpy arrays: the reference backend calls it as it is, the
cpu backend jitted (njit, cached). Returns 0, or an error code (see ERRORS) when LAMMPS's
generator would stop the run.
"""
from __future__ import annotations

import functools
import math

from numba import njit
from numba.extending import register_jitable

from .random_mars import mars_gaussian, mars_uniform

#: index of the gaussian's saved-deviate flag in the generator state (101 RanMars values first)
SAVE = 101
STATE_SIZE = 103
ERRORS = {1: "Invalid Rayleigh parameter", 2: "Invalid Bessel exponential distribution parameters"}


def reflect_stochastic(x, v, types, mass, order, rng, style, dim, side, coord, kt, wvel, accom):
    """Apply one wall to the atoms ``order`` (storage indices, stream order). side 0: lo wall
    (atoms with x < coord), 1: hi wall. kt = boltz T / mvv2e (velocity^2 * mass units):
    theta = kt / m. wvel, accom: 3 values each (the wall's velocity, accommodation)."""
    for n in range(order.shape[0]):
        i = order[n]
        xi = x[i, dim]
        sign = 0
        if side == 0 and xi < coord:
            sign = 1
        elif side == 1 and xi > coord:
            sign = -1
        if sign == 0:
            continue
        theta = kt / mass[types[i]]
        factor = math.sqrt(theta)
        timecol = (xi - coord) / v[i, dim]
        difftest = 0.0
        if style == 1:
            difftest = mars_uniform(rng)
        for d in range(3):
            x[i, d] -= v[i, d] * timecol
            if style == 0 or (style == 1 and difftest < accom[d]):
                if d != dim:
                    v[i, d] = wvel[d] + factor * mars_gaussian(rng, SAVE)
                else:
                    if factor <= 0.0:
                        return 1
                    u = mars_uniform(rng)
                    speed = 1.0e300 if u == 0.0 else factor * math.sqrt(-2.0 * math.log(u))
                    v[i, d] = sign * speed
            elif style == 1:
                if d == dim:
                    v[i, d] = -v[i, d]
            else:
                a = accom[d]
                if d != dim:
                    mu = (1.0 - a) * (v[i, d] - wvel[d])
                    sigma = math.sqrt((2.0 - a) * a * theta)
                    v[i, d] = wvel[d] + (mu + sigma * mars_gaussian(rng, SAVE))
                else:
                    if theta < 0.0 or a < 0.0 or a > 1.0:
                        return 2
                    v[i, d] = _besselexp(rng, theta, a, v[i, d])
            if d != dim:
                x[i, d] += v[i, d] * timecol
            else:
                x[i, d] = coord + v[i, d] * timecol
    return 0


def _besselexp(rng, theta, alpha, cp):
    """RanMars::besselexp: the CCL normal velocity after a hit at normal velocity ``cp``."""
    v1 = mars_uniform(rng)
    v2 = mars_uniform(rng)
    lg = math.log(v1)
    cross = 2.0 * math.sqrt(-2.0 * theta * (1.0 - alpha) * alpha * lg) * math.cos(2.0 * math.pi * v2) * cp
    base = (1.0 - alpha) * cp * cp - 2.0 * alpha * theta * lg
    if cp < 0.0:
        return math.sqrt(base + cross)
    return -math.sqrt(base - cross)


register_jitable(_besselexp)


@functools.lru_cache(maxsize=None)
def jitted():
    """The cpu backend's compiled form (on-disk cached)."""
    return njit(cache=True)(reflect_stochastic)
