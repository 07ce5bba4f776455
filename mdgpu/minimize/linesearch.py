"""Line searches along a search direction h (LAMMPS's MinLineSearch): ``min_modify line``
backtrack, quadratic (the default) and forcezero. Each returns 0 on success (positions at the
accepted point, forces and ``ecurrent`` there) or a stop condition, and sets ``alpha_final``.

Directional derivatives f.h are divided by the atom count when thermo normalises energies,
so they compare with the per-atom energies; every move starts again from the origin x0.
"""
from __future__ import annotations

import numpy as np

from .base import DOWNHILL, ETOL, ZEROALPHA, ZEROFORCE, ZEROQUAD, Minimizer

ALPHA_MAX = 1.0         # largest step along h, whatever dmax allows
ALPHA_REDUCE = 0.5      # backtracking factor
BACKTRACK_SLOPE = 0.4   # sufficient-decrease factor of the backtracking
QUADRATIC_TOL = 0.1     # how well the quadratic model must fit before its projection is used
EMACH = 1.0e-8          # energy changes below this are at machine accuracy
EPS_QUAD = 1.0e-28      # derivatives below this make the quadratic model meaningless


class LineSearchMin(Minimizer):
    vector_names = ("x0", "g", "h")

    def init_style(self):
        self.linemin = {"backtrack": self.linemin_backtrack, "quadratic": self.linemin_quadratic,
                        "forcezero": self.linemin_forcezero}[self.settings.line]
        self.x0 = self.g = self.h = None

    # --- shared pieces ------------------------------------------------------------------
    def _per_atom(self, v):
        return v / self.sim.state.natoms if self.norm else v

    def _start(self):
        """(f.h, max |h|) at the origin, which is stored in x0."""
        fh = self._per_atom(float((self.f * self.h).sum()))
        hmax = float(np.abs(self.h).max()) if self.h.size else 0.0
        return fh, hmax

    def alpha_step(self, alpha, resetflag):
        """Move to x0 + alpha h and evaluate (one force evaluation)."""
        st = self.sim.state
        st.x = self.x0 + alpha * self.h if alpha > 0.0 else self.x0.copy()
        self.neval += 1
        return self.energy_force(resetflag)

    def dir_deriv(self):
        """(f.f, f.h) at the current positions, per atom when normalised."""
        f = self.f
        return self._per_atom(float((f * f).sum())), self._per_atom(float((f * self.h).sum()))

    def reset_coords(self):
        # x0 keeps the image of the atoms' unwrapped positions: shift it where a wrap moved x.
        st = self.sim.state
        d = self.x0 - st.x
        if st.box.triclinic:  # a wrap moved x by a combination of the edge vectors
            self.x0 = st.x + st.box.minimum_image(d)
            return
        for k in range(3):
            if not st.box.periodic[k]:
                continue
            L = st.box.lengths[k]
            shift = np.round(d[:, k] / L)
            moved = shift != 0.0
            if moved.any():
                self.x0[moved, k] = st.x[moved, k] + (d[moved, k] - shift[moved] * L)

    # --- backtrack ----------------------------------------------------------------------
    def linemin_backtrack(self, eoriginal):
        fdoth, hmax = self._start()
        if fdoth <= 0.0:
            return DOWNHILL
        if hmax == 0.0:
            return ZEROFORCE
        alpha = min(ALPHA_MAX, self.settings.dmax / hmax)
        self.x0 = self.sim.state.x.copy()
        while True:
            self.ecurrent = self.alpha_step(alpha, True)
            self.alpha_final = alpha
            de_ideal = -BACKTRACK_SLOPE * alpha * fdoth
            de = self.ecurrent - eoriginal
            if de <= de_ideal:
                return 0
            alpha *= ALPHA_REDUCE
            self.alpha_final = alpha
            if alpha <= 0.0 or de_ideal >= -EMACH:
                self.ecurrent = self.alpha_step(0.0, False)
                return ETOL if de < 0.0 else ZEROALPHA

    # --- quadratic ----------------------------------------------------------------------
    def linemin_quadratic(self, eoriginal):
        """Backtracking, with a secant projection to f.h = 0 once the energy follows the
        quadratic model built from the derivatives at the last two points."""
        fdoth, hmax = self._start()
        if fdoth <= 0.0:
            return DOWNHILL
        if hmax == 0.0:
            return ZEROFORCE
        alphamax = min(ALPHA_MAX, self.settings.dmax / hmax)
        self.x0 = self.sim.state.x.copy()
        alpha = alphamax
        fhprev, engprev, alphaprev = fdoth, eoriginal, 0.0
        while True:
            self.alpha_final = alpha
            self.ecurrent = self.alpha_step(alpha, True)
            _, fh = self.dir_deriv()
            delfh = fh - fhprev
            if abs(fh) < EPS_QUAD or abs(delfh) < EPS_QUAD:
                self.ecurrent = self.alpha_step(0.0, False)
                return ZEROQUAD
            relerr = abs(1.0 - (0.5 * (alpha - alphaprev) * (fh + fhprev) + self.ecurrent) / engprev)
            alpha0 = alpha - (alpha - alphaprev) * fh / delfh
            if relerr <= QUADRATIC_TOL and 0.0 < alpha0 < alphamax:
                self.ecurrent = self.alpha_step(alpha0, True)
                if self.ecurrent - eoriginal < EMACH:
                    return 0
            de_ideal = -BACKTRACK_SLOPE * alpha * fdoth
            de = self.ecurrent - eoriginal
            if de <= de_ideal:
                return 0
            fhprev, engprev, alphaprev = fh, self.ecurrent, alpha
            alpha *= ALPHA_REDUCE
            self.alpha_final = alpha
            if alpha <= 0.0 or de_ideal >= -EMACH:
                self.ecurrent = self.alpha_step(0.0, False)
                return ZEROALPHA

    # --- forcezero ----------------------------------------------------------------------
    def linemin_forcezero(self, eoriginal):
        """Steps along h towards a zero of f.h (energy only guards against increases)."""
        ALPHA_FACT, ZERO_ENERGY, GRAD_TOL, MIN_ALPHA_FAC, LIMIT_BOOST = 0.1, 1e-12, 0.1, 1e-14, 4.0
        fdoth, hmax = self._start()
        if fdoth <= 0.0:
            return DOWNHILL
        if hmax == 0.0:
            return ZEROFORCE
        alpha_max = self.settings.dmax / hmax
        self.x0 = self.sim.state.x.copy()
        fh_curr = fh_orig = fdoth
        e_curr = eoriginal
        alpha = 0.0
        alpha_del = min(0.1 * abs(eoriginal) / fdoth, 0.5 * alpha_max)
        while True:
            backtrack = False
            fh_prev, e_prev = fh_curr, e_curr
            alpha += alpha_del
            self.alpha_final = alpha
            if alpha > alpha_max:
                alpha -= alpha_del
                self.alpha_final = alpha
                return 0
            e_curr = self.alpha_step(alpha, True)
            self.ecurrent = e_curr
            _, fh_curr = self.dir_deriv()
            de = e_curr - e_prev
            if de >= ZERO_ENERGY:
                backtrack = True
            if not backtrack and abs(fh_curr / fh_orig) <= GRAD_TOL:
                return 0
            if fh_curr < 0.0:
                backtrack = True
            if backtrack:
                alpha -= alpha_del
                self.alpha_final = alpha
                if fh_curr < 0.0:
                    alpha_del *= fh_prev / (fh_prev - fh_curr)
                else:
                    alpha_del *= ALPHA_FACT
                e_curr = e_prev
                self.ecurrent = e_curr
                fh_curr = fh_prev
                if hmax * alpha_del <= MIN_ALPHA_FAC:
                    e_curr = self.alpha_step(0.0, True)
                    self.ecurrent = e_curr
                    return ZEROALPHA
            else:
                boost = LIMIT_BOOST
                if fh_prev > fh_curr:
                    boost = fh_curr / (fh_prev - fh_curr)
                alpha_del *= min(boost, LIMIT_BOOST)
