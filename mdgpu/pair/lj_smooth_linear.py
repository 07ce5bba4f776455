"""``pair_style lj/smooth/linear``: force-shifted Lennard-Jones,
E(r) = LJ(r) - LJ(rc) - (r - rc) LJ'(rc) for r < rc, so energy and force are 0 at rc.

pair_coeff I J eps sigma [rc]; unset cross terms mix eps, sigma and rc by pair_modify mix, as
for lj/cut. LAMMPS accepts pair_modify shift and tail here and neither changes anything (the
energy is already 0 at rc; no tail correction). Kernel columns: lj1..lj4 as lj/cut,
ljcut = LJ(rc), dljcut = -LJ'(rc) (a force), rc.
"""
from __future__ import annotations

import numpy as np

from ..styles import pair_style
from ._base import EpsilonSigmaStyle


def evaluate(rsq, p, one):
    """f/r and energy of one pair at squared distance rsq (inside the cutoff), in one's dtype."""
    lj1, lj2, lj3, lj4, ljcut, dljcut, rc = p
    r2inv = one / rsq
    r6inv = r2inv * r2inv * r2inv
    rinv = np.sqrt(r2inv)
    forcelj = rinv * (r6inv * (lj1 * r6inv - lj2)) - dljcut
    r = np.sqrt(rsq)
    return forcelj * rinv, r6inv * (lj3 * r6inv - lj4) - ljcut + (r - rc) * dljcut


def params(coeff, ti, tj):
    return (coeff[ti, tj, 0], coeff[ti, tj, 1], coeff[ti, tj, 2], coeff[ti, tj, 3], coeff[ti, tj, 4],
            coeff[ti, tj, 5], coeff[ti, tj, 6])


@pair_style("lj/smooth/linear")
class LJSmoothLinear(EpsilonSigmaStyle):
    evaluate = staticmethod(evaluate)
    params = staticmethod(params)

    def kernel_columns(self, m, cut):
        eps, sig = m["epsilon"], m["sigma"]
        lj1, lj2 = 48.0 * eps * sig**12.0, 24.0 * eps * sig**6.0
        lj3, lj4 = 4.0 * eps * sig**12.0, 4.0 * eps * sig**6.0
        safe = np.where(cut > 0, cut, 1.0)  # row and column 0 are unused
        cut6inv = safe**-6.0
        ljcut = cut6inv * (lj3 * cut6inv - lj4)
        dljcut = (1.0 / safe) * cut6inv * (lj1 * cut6inv - lj2)
        return [lj1, lj2, lj3, lj4, ljcut, dljcut, cut]
