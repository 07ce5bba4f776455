"""``pair_style soft``: E(r) = A [1 + cos(pi r / rc)] for r < rc (a cosine bump, finite at r = 0).

pair_coeff I J A [rc]. Unset cross terms: A = sqrt(A_i A_j) always (LAMMPS mixes the prefactor
geometrically whatever pair_modify mix says); rc follows pair_modify mix. pair_modify shift
and tail are accepted and change nothing (E(rc) = 0; no tail correction), as in LAMMPS.
Kernel columns: A, pi / rc. Coincident atoms (r = 0) are not handled: LAMMPS gives them zero
force, here f/r is 0/0 and the run's finiteness check stops it.
"""
from __future__ import annotations

import math

import numpy as np

from ..styles import pair_style
from ._base import PairStyle, mix_distance


def evaluate(rsq, p, one):
    """f/r and energy of one pair at squared distance rsq (inside the cutoff), in one's dtype."""
    a, k = p
    r = np.sqrt(rsq)
    arg = k * r
    return a * np.sin(arg) * k / r, a * (one + np.cos(arg))


def params(coeff, ti, tj):
    return coeff[ti, tj, 0], coeff[ti, tj, 1]


@pair_style("soft")
class Soft(PairStyle):
    coeff_names = ("a",)
    evaluate = staticmethod(evaluate)
    params = staticmethod(params)

    def usage(self):
        return "pair_style soft RC"

    def coeff_usage(self):
        return "pair_coeff I J A [RC]"

    def mix_pair(self, i, j, v):
        a, cut = v["a"], self.cut
        return (np.sqrt(a[i, i] * a[j, j]),), mix_distance(cut[i, i], cut[j, j], self.mix)

    def kernel_columns(self, m, cut):
        safe = np.where(cut > 0, cut, 1.0)  # row and column 0 are unused
        return [m["a"], math.pi / safe]
