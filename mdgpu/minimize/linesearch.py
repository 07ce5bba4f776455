"""Line searches along a search direction h (LAMMPS's MinLineSearch): ``min_modify line``
backtrack, quadratic (the default) and forcezero. Each returns 0 on success (positions at the
accepted point, forces and ``ecurrent`` there) or a stop condition, and sets ``alpha_final``.

Directional derivatives f.h are divided by the atom count when thermo normalises energies,
so they compare with the per-atom energies; every move starts again from the origin x0.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..backends.host_min_vectors import ABSMAX, DOT
from .base import DOWNHILL, ETOL, ZEROALPHA, ZEROFORCE, ZEROQUAD, Minimizer

ALPHA_MAX = 1.0         # largest step along h, whatever dmax allows
ALPHA_REDUCE = 0.5      # backtracking factor
BACKTRACK_SLOPE = 0.4   # sufficient-decrease factor of the backtracking
QUADRATIC_TOL = 0.1     # how well the quadratic model must fit before its projection is used
EMACH = 1.0e-8          # energy changes below this are at machine accuracy
EPS_QUAD = 1.0e-28      # derivatives below this make the quadratic model meaningless


class LineSearchMin(Minimizer):
    searchflag = True

    def init_style(self):
        self.linemin = {"backtrack": self.linemin_backtrack, "quadratic": self.linemin_quadratic,
                        "forcezero": self.linemin_forcezero}[self.settings.line]
        # search direction and previous force of the extra global dof (fix box/relax)
        self.gextra = np.zeros(self.nextra)
        self.hextra = np.zeros(self.nextra)
        self.box_store = None

    # --- shared pieces ------------------------------------------------------------------
    def _per_atom(self, v):
        return v / self.sim.state.natoms if self.norm else v

    def _start(self):
        """(f.h, max |h|) at the origin, which is stored in x0."""
        fh, hmax = self.vec.reduce((DOT, "f", "h"), (ABSMAX, "h", None))
        for k in range(self.nextra):
            fh += self.fextra[k] * self.hextra[k]
        fh = self._per_atom(fh)
        return fh, hmax

    def _alpha_limit(self, alpha_cap, hmax):
        """(largest step, max |h|): no coordinate moves more than dmax, no extra dof more
        than its fix allows, the step at most ``alpha_cap``."""
        dmax = self.settings.dmax
        if not self.nextra:
            return min(alpha_cap, dmax / hmax), hmax
        alpha = min(alpha_cap, dmax / hmax if hmax > 0.0 else math.inf)
        k = 0
        for fix in self.extra_fixes:
            n = fix.min_dof()
            alpha = min(alpha, fix.max_alpha(self.hextra[k:k + n]))
            k += n
        for he in self.hextra:
            hmax = max(hmax, abs(he))
        return alpha, hmax

    def _store(self):
        """The line search's origin: positions, and the box of the extra dof's fixes."""
        st = self.sim.state
        self.vec.copy("x0", "x")
        if self.nextra:
            b = st.box
            self.box_store = dataclasses.replace(b, lo=np.array(b.lo, dtype=np.float64),
                                                 hi=np.array(b.hi, dtype=np.float64))
            for fix in self.extra_fixes:
                fix.min_store(self.sim)

    def _reset_ref(self):
        """After a successful line search: fixes that reset their reference state (nreset)
        make the energy evaluated again (not counted, as LAMMPS's)."""
        if any([fix.min_reset_ref(self.sim) for fix in self.extra_fixes]):
            self.ecurrent = self.energy_force(True)

    def _extra_step(self, alpha):
        """Move the extra dof to origin + alpha hextra (box/relax: box and atoms, through the
        backend's box_set: on the device where the atoms are)."""
        sim = self.sim
        k = 0
        for fix in self.extra_fixes:
            n = fix.min_dof()
            fix.min_step(sim, alpha, self.hextra[k:k + n], move_atoms=alpha > 0.0)
            k += n

    def alpha_step(self, alpha, resetflag):
        """Move to x0 + alpha h and evaluate (one force evaluation)."""
        vec = self.vec
        if self.nextra:
            # as LAMMPS: the box back to the origin, x = x0, then box and x0 strained
            # together, then the atoms' step
            self._extra_step(0.0)
            vec.copy("x", "x0")
            if alpha > 0.0:
                self._extra_step(alpha)
                vec.lincomb("x", 1.0, "x", alpha, "h")
        elif alpha > 0.0:
            vec.lincomb("x", 1.0, "x0", alpha, "h")
        else:
            vec.copy("x", "x0")
        self.neval += 1
        return self.energy_force(resetflag)

    def dir_deriv(self):
        """(f.f, f.h) at the current positions, per atom when normalised."""
        ff, fh = self.vec.reduce((DOT, "f", "f"), (DOT, "f", "h"))
        for k in range(self.nextra):
            ff += self.fextra[k] * self.fextra[k]
            fh += self.fextra[k] * self.hextra[k]
        return self._per_atom(ff), self._per_atom(fh)

    def reset_coords(self):
        # x0 keeps the image of the atoms' unwrapped positions, by the images of the box at
        # the line search's origin (LAMMPS's store_box)
        self.vec.reset_x0(self.box_store if self.nextra else self.sim.state.box)

    # --- backtrack ----------------------------------------------------------------------
    def linemin_backtrack(self, eoriginal):
        fdoth, hmax = self._start()
        if fdoth <= 0.0:
            return DOWNHILL
        if hmax == 0.0 and not self.nextra:
            return ZEROFORCE
        alpha, hmax = self._alpha_limit(ALPHA_MAX, hmax)
        if hmax == 0.0:
            return ZEROFORCE
        self._store()
        while True:
            self.ecurrent = self.alpha_step(alpha, True)
            self.alpha_final = alpha
            de_ideal = -BACKTRACK_SLOPE * alpha * fdoth
            de = self.ecurrent - eoriginal
            if de <= de_ideal:
                self._reset_ref()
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
        if hmax == 0.0 and not self.nextra:
            return ZEROFORCE
        alphamax, hmax = self._alpha_limit(ALPHA_MAX, hmax)
        if hmax == 0.0:
            return ZEROFORCE
        self._store()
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
                    self._reset_ref()
                    return 0
            de_ideal = -BACKTRACK_SLOPE * alpha * fdoth
            de = self.ecurrent - eoriginal
            if de <= de_ideal:
                self._reset_ref()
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
        if hmax == 0.0 and not self.nextra:
            return ZEROFORCE
        alpha_max, hmax = self._alpha_limit(math.inf, hmax)
        if hmax == 0.0:
            return ZEROFORCE
        self._store()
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
                self._reset_ref()
                return 0
            e_curr = self.alpha_step(alpha, True)
            self.ecurrent = e_curr
            _, fh_curr = self.dir_deriv()
            de = e_curr - e_prev
            if de >= ZERO_ENERGY:
                backtrack = True
            if not backtrack and abs(fh_curr / fh_orig) <= GRAD_TOL:
                self._reset_ref()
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
