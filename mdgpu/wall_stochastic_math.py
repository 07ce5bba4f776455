"""One stochastic reflecting wall (fix wall/reflect/stochastic): what happens to an atom found
past it, shared by the host backends and the cuda kernel (backends/cuda/stochastic_wall.py).

The atom is moved back along its path to the wall, given a new velocity drawn for the wall's
model, and moved on from the wall for the rest of that path's time. The draws come from one
RanMars stream in LAMMPS's storage order, so which numbers an atom gets depends on every atom
before it: the loop over atoms is serial by nature.

Models (``style``): 0 diffusive (tangential gaussians about the wall velocity, a Rayleigh
normal speed), 1 maxwell (one uniform per atom picks, per direction, diffusive or specular
against the accommodation coefficient), 2 ccl (Cercignani-Lampis: tangential gaussians about
the partly kept velocity, a Bessel-exponential normal velocity).

Wall parameters ``p`` (float64): coord (distance), boltz T (energy), mvv2e, wall velocity
(3), accommodation (3): see PARAMS; theta = boltz T / (m mvv2e) in LAMMPS's order. Generator state ``rng`` (float64,
STATE_SIZE): RanMars's 101 values, the gaussian's saved deviate (flag, value), and the error
code the device kernel leaves (0 or a key of ERRORS). Plain Python over arrays: the reference
backend calls it as it is, the cpu backend jitted, the cuda kernel as device functions.
"""
from __future__ import annotations

import functools
import math

from numba import njit
from numba.extending import register_jitable

from .random_mars import mars_gaussian, mars_uniform

SAVE = 101       # rng[SAVE], rng[SAVE + 1]: the gaussian's pending deviate
ERROR = 103      # rng[ERROR]: the device kernel's error code
STATE_SIZE = 104
PARAMS = 9       # coord, boltz T, mvv2e, vx, vy, vz, ax, ay, az
ERRORS = {1: "Invalid Rayleigh parameter", 2: "Invalid Bessel exponential distribution parameters"}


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


def reflect_one(x, v, theta, rng, style, dim, sign, coord, p):
    """The atom at x, v (3 values each, changed in place) past the wall at ``coord`` (sign +1:
    a lo wall, -1: a hi wall); theta = kT/m. Returns 0 or an error code (ERRORS)."""
    factor = math.sqrt(theta)
    timecol = (x[dim] - coord) / v[dim]
    difftest = 0.0
    if style == 1:
        difftest = mars_uniform(rng)
    for d in range(3):
        x[d] -= v[d] * timecol
        if style == 0 or (style == 1 and difftest < p[6 + d]):
            if d != dim:
                v[d] = p[3 + d] + factor * mars_gaussian(rng, SAVE)
            else:
                if factor <= 0.0:
                    return 1
                u = mars_uniform(rng)
                speed = 1.0e300 if u == 0.0 else factor * math.sqrt(-2.0 * math.log(u))
                v[d] = sign * speed
        elif style == 1:
            if d == dim:
                v[d] = -v[d]
        else:
            a = p[6 + d]
            if d != dim:
                mu = (1.0 - a) * (v[d] - p[3 + d])
                sigma = math.sqrt((2.0 - a) * a * theta)
                v[d] = p[3 + d] + (mu + sigma * mars_gaussian(rng, SAVE))
            else:
                if theta < 0.0 or a < 0.0 or a > 1.0:
                    return 2
                v[d] = _besselexp(rng, theta, a, v[d])
        if d != dim:
            x[d] += v[d] * timecol
        else:
            x[d] = coord + v[d] * timecol
    return 0


def crossing(xd, coord, side):
    """+1 for an atom below a lo wall (side 0), -1 above a hi wall (side 1), else 0."""
    if side == 0 and xd < coord:
        return 1
    if side == 1 and xd > coord:
        return -1
    return 0


register_jitable(_besselexp)
register_jitable(reflect_one)
register_jitable(crossing)


def reflect_stochastic(x, v, types, mass, order, rng, style, dim, side, p):
    """Apply one wall to the atoms ``order`` (storage indices in stream order) of the host
    arrays x, v (N x 3, float64); ``mass`` per type. Returns 0 or an error code."""
    coord = p[0]
    for n in range(order.shape[0]):
        i = order[n]
        sign = crossing(x[i, dim], coord, side)
        if sign == 0:
            continue
        code = reflect_one(x[i], v[i], p[1] / (mass[types[i]] * p[2]), rng, style, dim, sign, coord, p)
        if code != 0:
            return code
    return 0


@functools.lru_cache(maxsize=None)
def jitted():
    """The cpu backend's compiled form (on-disk cached)."""
    return njit(cache=True)(reflect_stochastic)
