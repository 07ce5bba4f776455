"""Marsaglia's lagged-Fibonacci + arithmetic generator as LAMMPS seeds it (RanMars).

``fix langevin`` draws from it; reproducing it gives the same random forces as LAMMPS when
atoms are visited in the same order. State: u[1..97] and (c, i97, j97) in one float64 vector.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit
from numba.extending import register_jitable

from .errors import MdgpuError


@njit(cache=True)
def _seed(seed, u, st):
    ij = (seed - 1) // 30082
    kl = (seed - 1) - 30082 * ij
    i = (ij // 177) % 177 + 2
    j = ij % 177 + 2
    k = (kl // 169) % 178 + 1
    l = kl % 169
    for ii in range(1, 98):
        s = 0.0
        t = 0.5
        for _ in range(24):
            m = ((i * j) % 179) * k % 179
            i = j
            j = k
            k = m
            l = (53 * l + 1) % 169
            if (l * m) % 64 >= 32:
                s = s + t
            t = 0.5 * t
        u[ii] = s
    st[0] = 362436.0 / 16777216.0  # c
    st[1] = 97.0                   # i97
    st[2] = 33.0                   # j97


def ranmars_fill(vec, out, count):
    """Draw ``count`` uniforms into out[0:count], advancing the state ``vec`` (101 float64:
    u[1..97] at 1..97, then c, i97, j97 at 98, 99, 100). Plain arithmetic so that it runs
    jitted on the host and as a one-thread device function (cuda backend)."""
    cd = 7654321.0 / 16777216.0
    cm = 16777213.0 / 16777216.0
    c = vec[98]
    i97 = int(vec[99])
    j97 = int(vec[100])
    for n in range(count):
        uni = vec[i97] - vec[j97]
        if uni < 0.0:
            uni += 1.0
        vec[i97] = uni
        i97 -= 1
        if i97 == 0:
            i97 = 97
        j97 -= 1
        if j97 == 0:
            j97 = 97
        c -= cd
        if c < 0.0:
            c += cm
        uni -= c
        if uni < 0.0:
            uni += 1.0
        out[n] = uni
    vec[98] = c
    vec[99] = i97
    vec[100] = j97


_fill_host = njit(cache=True)(ranmars_fill)
STATE_SIZE = 101


class RanMars:
    """LAMMPS's RanMars(seed); ``vec`` is its whole state (see :func:`ranmars_fill`)."""

    def __init__(self, seed: int):
        if seed <= 0 or seed > 900000000:
            raise MdgpuError(f"random seed must be in 1..900000000, got {seed}")
        u = np.zeros(98)
        st = np.zeros(3)
        _seed(seed, u, st)
        self.vec = np.concatenate([u, st])
        self.uniform(1)  # LAMMPS draws one number at construction

    def uniform(self, n: int) -> np.ndarray:
        out = np.empty(n)
        _fill_host(self.vec, out, n)
        return out


# --- single draws inside scalar programs (fix temp/csvr) -----------------------------------
# Plain functions over the state vector, made callable from njit and numba.cuda device code
# (register_jitable), so a scalar program draws on the backend: on cuda, in its one thread.

def mars_uniform(vec):
    """One uniform from the RanMars state ``vec`` (layout of :func:`ranmars_fill`)."""
    i97 = int(vec[99])
    j97 = int(vec[100])
    uni = vec[i97] - vec[j97]
    if uni < 0.0:
        uni += 1.0
    vec[i97] = uni
    i97 -= 1
    if i97 == 0:
        i97 = 97
    j97 -= 1
    if j97 == 0:
        j97 = 97
    c = vec[98] - 7654321.0 / 16777216.0
    if c < 0.0:
        c += 16777213.0 / 16777216.0
    vec[98] = c
    vec[99] = i97
    vec[100] = j97
    uni -= c
    if uni < 0.0:
        uni += 1.0
    return uni


def mars_gaussian(vec, save):
    """RanMars::gaussian (polar Box-Muller, two deviates per accepted pair: the second is kept
    in vec[save + 1], vec[save] = 1 while it is pending)."""
    if vec[save] != 0.0:
        vec[save] = 0.0
        return vec[save + 1]
    while True:
        v1 = 2.0 * mars_uniform(vec) - 1.0
        v2 = 2.0 * mars_uniform(vec) - 1.0
        rsq = v1 * v1 + v2 * v2
        if rsq < 1.0 and rsq != 0.0:
            break
    fac = math.sqrt(-2.0 * math.log(rsq) / rsq)
    vec[save + 1] = v1 * fac
    vec[save] = 1.0
    return v2 * fac


register_jitable(mars_uniform)
register_jitable(mars_gaussian)


def gaussian_fill(vec, save, out, count):
    """Draw ``count`` RanMars gaussians into out[0:count] in sequence (fix langevin gjf), the
    pending second deviate kept at vec[save], vec[save + 1] (see :func:`mars_gaussian`)."""
    for n in range(count):
        out[n] = mars_gaussian(vec, save)


register_jitable(gaussian_fill)
_gaussian_host = njit(cache=True)(gaussian_fill)
