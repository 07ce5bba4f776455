"""``pair_style lj/cut``: Lennard-Jones 12-6, E = 4 eps [(sigma/r)^12 - (sigma/r)^6] - offset, r < rc.

Unset cross terms mix by pair_modify mix (geometric by default); pair_modify shift yes makes
the offset E(rc); pair_modify tail yes adds the homogeneous-fluid tail correction (LAMMPS's
rules). Kernel columns: lj1 = 48 eps sigma^12, lj2 = 24 eps sigma^6, lj3 = 4 eps sigma^12,
lj4 = 4 eps sigma^6, offset.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import MdgpuError
from ..styles import pair_style
from ._base import EpsilonSigmaStyle


def evaluate(rsq, p, one):
    """f/r and energy of one pair at squared distance rsq (inside the cutoff), in one's dtype."""
    lj1, lj2, lj3, lj4, offset = p
    r2inv = one / rsq
    r6inv = r2inv * r2inv * r2inv
    forcelj = r6inv * (lj1 * r6inv - lj2)
    return forcelj * r2inv, r6inv * (lj3 * r6inv - lj4) - offset


def params(coeff, ti, tj):
    return coeff[ti, tj, 0], coeff[ti, tj, 1], coeff[ti, tj, 2], coeff[ti, tj, 3], coeff[ti, tj, 4]


@pair_style("lj/cut")
class LJCut(EpsilonSigmaStyle):
    evaluate = staticmethod(evaluate)
    params = staticmethod(params)

    def tables(self, type_counts=None):
        if self.shift and self.tail:
            # The tail correction assumes the unshifted potential beyond rc (LAMMPS refuses too).
            raise MdgpuError("pair_modify shift yes and tail yes cannot be used together")
        return super().tables(type_counts)

    def kernel_columns(self, m, cut):
        eps, sig = m["epsilon"], m["sigma"]
        offset = np.zeros_like(eps)
        if self.shift:
            with np.errstate(divide="ignore", invalid="ignore"):
                ratio = np.where(cut > 0, sig / np.where(cut > 0, cut, 1.0), 0.0)
            offset = 4.0 * eps * (ratio**12.0 - ratio**6.0)
        return [48.0 * eps * sig**12.0, 24.0 * eps * sig**6.0, 4.0 * eps * sig**12.0, 4.0 * eps * sig**6.0, offset]

    def tail_correction(self, m, cut, counts):
        eps, sig = m["epsilon"], m["sigma"]
        etail = ptail = 0.0
        n = self.ntypes + 1
        for i in range(1, n):
            for j in range(i, n):
                sig2 = sig[i, j] * sig[i, j]
                sig6 = sig2 * sig2 * sig2
                rc3 = cut[i, j] * cut[i, j] * cut[i, j]
                rc6 = rc3 * rc3
                rc9 = rc3 * rc6
                pre = 8.0 * math.pi * counts[i] * counts[j] * eps[i, j] * sig6 / (9.0 * rc9)
                # Unordered pair (i, j) with i != j appears twice in the double sum over types.
                factor = 1.0 if i == j else 2.0
                e_ij = pre * (sig6 - 3.0 * rc6)
                p_ij = 2.0 * pre * (2.0 * sig6 - 3.0 * rc6)
                etail += factor * e_ij
                ptail += factor * p_ij
        return etail, ptail
