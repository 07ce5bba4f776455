"""Flat-wall interactions of fix wall/lj93, wall/lj126, wall/lj1043 and wall/harmonic:
coefficients (LAMMPS's FixWall*::precompute) and the per-atom force and energy of one wall,
one plain scalar function used jitted on the host and inlined on the device, so every
backend evaluates the same formula. Units: distance, energy, force of the run's unit style.
"""
from __future__ import annotations

import math

import numpy as np
from numba.extending import register_jitable

LJ93, LJ126, LJ1043, HARMONIC = range(4)
NCOEFF = 8  # c0..c6, offset


def wall_coefficients(style, epsilon, sigma, cutoff):
    """The NCOEFF float64 coefficients of one wall (the last one is the energy offset)."""
    c = np.zeros(NCOEFF)
    if style == LJ93:
        c[0] = 6.0 / 5.0 * epsilon * sigma ** 9.0
        c[1] = 3.0 * epsilon * sigma ** 3.0
        c[2] = 2.0 / 15.0 * epsilon * sigma ** 9.0
        c[3] = epsilon * sigma ** 3.0
        rinv = 1.0 / cutoff
        r2inv = rinv * rinv
        r4inv = r2inv * r2inv
        c[7] = c[2] * r4inv * r4inv * rinv - c[3] * r2inv * rinv
    elif style == LJ126:
        c[0] = 48.0 * epsilon * sigma ** 12.0
        c[1] = 24.0 * epsilon * sigma ** 6.0
        c[2] = 4.0 * epsilon * sigma ** 12.0
        c[3] = 4.0 * epsilon * sigma ** 6.0
        r2inv = 1.0 / (cutoff * cutoff)
        r6inv = r2inv * r2inv * r2inv
        c[7] = r6inv * (c[2] * r6inv - c[3])
    elif style == LJ1043:
        two_pi = 2.0 * math.pi
        c[0] = two_pi * 2.0 / 5.0 * epsilon * sigma ** 10.0
        c[1] = two_pi * epsilon * sigma ** 4.0
        c[2] = two_pi * 2.0 ** 0.5 / 3 * epsilon * sigma ** 3.0
        c[3] = 0.61 / 2.0 ** 0.5 * sigma
        c[4] = c[0] * 10.0
        c[5] = c[1] * 4.0
        c[6] = c[2] * 3.0
        rinv = 1.0 / cutoff
        r2inv = rinv * rinv
        r4inv = r2inv * r2inv
        c[7] = c[0] * r4inv * r4inv * r2inv - c[1] * r4inv - c[2] * (cutoff + c[3]) ** -3.0
    else:
        c[0] = epsilon
        c[1] = cutoff
    return c


def wall_terms(style, delta, c):
    """(force magnitude along the wall normal away from the wall, energy) of an atom at
    distance ``delta`` (0 < delta < cutoff) from the wall."""
    if style == HARMONIC:
        dr = c[1] - delta
        return 2.0 * c[0] * dr, c[0] * dr * dr
    rinv = 1.0 / delta
    r2inv = rinv * rinv
    if style == LJ93:
        r4inv = r2inv * r2inv
        r10inv = r4inv * r4inv * r2inv
        return (c[0] * r10inv - c[1] * r4inv,
                c[2] * r4inv * r4inv * rinv - c[3] * r2inv * rinv - c[7])
    if style == LJ126:
        r6inv = r2inv * r2inv * r2inv
        return r6inv * (c[0] * r6inv - c[1]) * rinv, r6inv * (c[2] * r6inv - c[3]) - c[7]
    r4inv = r2inv * r2inv
    r10inv = r4inv * r4inv * r2inv
    return (c[4] * r10inv * rinv - c[5] * r4inv * rinv - c[6] * (delta + c[3]) ** -4.0,
            c[0] * r10inv - c[1] * r4inv - c[2] * (delta + c[3]) ** -3.0 - c[7])


register_jitable(wall_terms)
