"""What every pair style shares: LAMMPS's pair_style / pair_coeff / pair_modify handling,
mixing of unset I,J pairs, and the dense tables the backends' drivers read.

A style subclass names its per-pair coefficients (``coeff_names``: the pair_coeff values
after I J, before the optional cutoff), validates them (``check``), mixes an unset pair
(``mix_pair``), turns mixed coefficients into kernel columns (``kernel_columns``) and, if it
has one, a tail correction. Its module holds the per-pair evaluator
``evaluate(rsq, p, one) -> (f/r, energy)`` and ``params(coeff, ti, tj) -> p`` as plain
functions: arithmetic only, so the same code runs on numpy arrays, in numba and in numba.cuda.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..errors import MdgpuError
from ..parse import check_args, finite, type_bounds, yesno

MIX_RULES = ("geometric", "arithmetic", "sixthpower")


def _sixth_energy(eps1, eps2, sig1, sig2):
    return 2.0 * math.sqrt(eps1 * eps2) * sig1**3.0 * sig2**3.0 / (sig1**6.0 + sig2**6.0)


def _sixth_distance(sig1, sig2):
    return (0.5 * (sig1**6.0 + sig2**6.0)) ** (1.0 / 6.0)


def _elementwise(f, *args):
    """``f`` on scalars, or element by element on arrays with Python's float pow (numpy's
    vectorised pow may differ from LAMMPS's libm in the last bit)."""
    if all(np.ndim(a) == 0 for a in args):
        return f(*args)
    return np.frompyfunc(f, len(args), 1)(*args).astype(np.float64)


def mix_energy(eps1, eps2, sig1, sig2, rule):
    """LAMMPS's Pair::mix_energy, on scalars or arrays of type pairs."""
    if rule == "sixthpower":
        return _elementwise(_sixth_energy, eps1, eps2, sig1, sig2)
    return np.sqrt(eps1 * eps2)  # correctly rounded, as libm's sqrt


def mix_distance(sig1, sig2, rule):
    """LAMMPS's Pair::mix_distance, on scalars or arrays of type pairs."""
    if rule == "geometric":
        return np.sqrt(sig1 * sig2)
    if rule == "arithmetic":
        return 0.5 * (sig1 + sig2)
    return _elementwise(_sixth_distance, sig1, sig2)


@dataclass
class PairTables:
    """Dense tables, 1-based types, for the backends' pair drivers.

    coeff: (ntypes+1, ntypes+1, ncoeff) float64, the style's kernel columns per type pair;
    cutsq, cut: (ntypes+1, ntypes+1) float64 (distance^2, distance); cut_max: largest cut.
    etail, ptail: tail corrections (energy, virial), divided by the volume at use.
    evaluate, params: the style's per-pair evaluator and coefficient loader (module-level).
    """

    coeff: np.ndarray
    cutsq: np.ndarray
    cut: np.ndarray
    cut_max: float
    etail: float
    ptail: float
    evaluate: Callable
    params: Callable
    style: str = ""


class PairStyle:
    """Per-pair coefficients as the user set them, for one LAMMPS pair style."""

    style = ""  # set by @pair_style
    coeff_names: tuple = ()
    #: module-level evaluator and coefficient loader of the style (see module docstring)
    evaluate: Callable = None
    params: Callable = None

    def __init__(self, ntypes: int | None = None, cut_global: float | None = None):
        self.ntypes = None
        self.cut_global = None
        self.mix = "geometric"
        self.shift = False
        self.tail = False
        #: type pairs (i, j) left out of the neighbour list (neigh_modify exclude type)
        self.exclude = ()
        if cut_global is not None:
            self.set_global_cut(cut_global)
        if ntypes is not None:
            self.allocate(ntypes)

    # --- LAMMPS commands -----------------------------------------------------------------
    def usage(self):
        return f"pair_style {self.style} RC"

    def settings(self, args):
        """pair_style arguments: the global cutoff (the same style again resets set pairs' cutoffs)."""
        check_args(args, 1, self.usage())
        if len(args) > 1:
            raise MdgpuError(f"pair_style {self.style} takes one argument, the global cutoff")
        rc = finite(args[0], "cutoff")
        if rc <= 0.0:
            raise MdgpuError(f"cutoff must be positive, got {args[0]}")
        self.set_global_cut(rc)

    def set_global_cut(self, rc):
        if rc <= 0.0:
            raise MdgpuError(f"cutoff must be positive, got {rc}")
        self.cut_global = rc
        if self.ntypes is not None:
            self.cut[self.setflag] = rc

    def allocate(self, ntypes):
        """Per-pair arrays once the type count is known (LAMMPS allocates at the first pair_coeff)."""
        self.ntypes = ntypes
        n = ntypes + 1
        self.values = {name: np.zeros((n, n)) for name in self.coeff_names}
        for name, arr in self.values.items():
            setattr(self, name, arr)
        self.cut = np.zeros((n, n))
        self.setflag = np.zeros((n, n), dtype=bool)

    def coeff_usage(self):
        return f"pair_coeff I J {' '.join(c.upper() for c in self.coeff_names)} [RC]"

    def coeff(self, args):
        """pair_coeff arguments: I J, the style's coefficients, an optional cutoff."""
        nc = len(self.coeff_names)
        check_args(args, 2 + nc, self.coeff_usage())
        if len(args) > 3 + nc:
            raise MdgpuError(f"too many arguments (usage: {self.coeff_usage()})")
        ilo, ihi = type_bounds(args[0], self.ntypes)
        jlo, jhi = type_bounds(args[1], self.ntypes)
        vals = [finite(w, name) for w, name in zip(args[2:], self.coeff_names + ("cutoff",))]
        count = 0
        # one row at a time: pair_coeff * * with N types is N numpy calls, not N^2/2 Python ones
        for i in range(ilo, ihi + 1):
            js = np.arange(max(jlo, i), jhi + 1)
            if len(js):
                self.set(i, js, *vals)
                count += len(js)
        if count == 0:
            raise MdgpuError("no type pair i <= j in these ranges (write the smaller type first)")

    def data_coeff(self, i, j, vals, where):
        """A line of a data file's Pair Coeffs / PairIJ Coeffs section."""
        nc = len(self.coeff_names)
        if len(vals) not in (nc, nc + 1):
            raise MdgpuError(f"{where}: {self.style} pair coefficients are {' '.join(self.coeff_names)} [cutoff]")
        self.set(i, j, *vals)

    def modify(self, key, val):
        """One pair_modify keyword; shift and tail act only in styles with an offset / tail."""
        if key == "shift":
            self.shift = yesno(val, key)
        elif key == "tail":
            self.tail = yesno(val, key)
        elif key == "mix":
            if val not in MIX_RULES:
                raise MdgpuError(f"expected geometric, arithmetic or sixthpower, got {val!r}")
            self.mix = val
        else:
            raise MdgpuError(f"unknown pair_modify keyword {key}")

    # --- restart files -----------------------------------------------------------------------
    def state_dict(self) -> dict:
        """What pair_style, pair_coeff and pair_modify set (arrays and plain values), for
        restart files; the per-coefficient attributes alias ``values`` and are left out."""
        return {k: v for k, v in vars(self).items() if k not in self.coeff_names}

    def load_state(self, state: dict) -> None:
        vars(self).update(state)
        for name, arr in (getattr(self, "values", None) or {}).items():
            setattr(self, name, arr)

    # --- coefficients ----------------------------------------------------------------------
    def set(self, i: int, j: int, *vals) -> None:
        """Set the coefficients of type pair (i, j), i <= j, both 1-based (or index arrays of
        pairs); a value after the style's coefficients is the pair's cutoff."""
        nc = len(self.coeff_names)
        coeffs, rest = vals[:nc], vals[nc:]
        if len(coeffs) != nc or len(rest) > 1:
            raise MdgpuError(f"{self.style} takes {nc} coefficients and an optional cutoff")
        self.check(*coeffs)
        rc = self.cut_global if not rest or rest[0] is None else rest[0]
        if rc <= 0.0:
            raise MdgpuError(f"cutoff must be positive, got {rc}")
        for name, v in zip(self.coeff_names, coeffs):
            self.values[name][i, j] = v
        self.cut[i, j] = rc
        self.setflag[i, j] = True

    def check(self, *coeffs):
        """Refuse coefficient values the style cannot use (MdgpuError)."""

    def mix_pair(self, i, j, mixed):
        """Coefficients (tuple in coeff_names order) and cutoff of an unset pair i < j from the
        like pairs; ``mixed[name]`` holds the like-pair values."""
        raise NotImplementedError

    def mixed(self):
        """({name: (n, n) array}, cut (n, n)): every pair set or mixed, symmetric."""
        n = self.ntypes + 1
        for i in range(1, n):
            # As in LAMMPS, mixing needs every like pair: a set cross term does not excuse i-i.
            if not self.setflag[i, i]:
                raise MdgpuError(f"pair coefficients are not set for type pair {i} {i}")
        out = {name: np.zeros((n, n)) for name in self.coeff_names}
        cut = np.zeros((n, n))
        # row by row, each row's pairs j >= i at once: N numpy calls for N types
        for i in range(1, n):
            js = np.arange(i, n)
            given = self.setflag[i, i:]
            vals = {name: self.values[name][i, i:].copy() for name in self.coeff_names}
            c = self.cut[i, i:].copy()
            if not given.all():
                mj = js[~given]
                mixed_vals, mixed_cut = self.mix_pair(np.full(len(mj), i), mj, self.values)
                for name, v in zip(self.coeff_names, mixed_vals):
                    vals[name][~given] = v
                c[~given] = mixed_cut
            for name in self.coeff_names:
                out[name][i, i:] = vals[name]
                out[name][i:, i] = vals[name]
            cut[i, i:] = c
            cut[i:, i] = c
        return out, cut

    def kernel_columns(self, m, cut):
        """The kernel's coefficient columns, a list of (n, n) arrays, from mixed values."""
        raise NotImplementedError

    def tail_correction(self, m, cut, counts):
        """(etail, ptail) of a homogeneous fluid; 0 for styles without one."""
        return 0.0, 0.0

    def tables(self, type_counts: np.ndarray | None = None) -> PairTables:
        """Mix unset pairs and build kernel tables. ``type_counts[t]``: atoms of type t (for tail)."""
        if self.ntypes is None:
            raise MdgpuError("pair coefficients are not set (pair_coeff)")
        m, cut = self.mixed()
        n = self.ntypes + 1
        coeff = np.ascontiguousarray(np.stack(self.kernel_columns(m, cut), axis=-1))
        etail = ptail = 0.0
        if self.tail:
            counts = np.zeros(n) if type_counts is None else np.asarray(type_counts, dtype=float)
            etail, ptail = self.tail_correction(m, cut, counts)
        mod = type(self)
        cut_max = float(cut[1:, 1:].max()) if n > 1 else 0.0
        cut = self._excluded(cut)
        return PairTables(coeff=coeff, cutsq=cut * cut, cut=cut,
                          cut_max=cut_max, etail=etail, ptail=ptail,
                          evaluate=mod.evaluate, params=mod.params, style=self.style)

    def _excluded(self, cut):
        """``cut`` with the excluded type pairs at 0: the backends leave a pair with no cutoff
        out of their neighbour lists and kernels, so it has no force, energy or virial and
        is not counted among the neighbours, as LAMMPS's exclusion. The tail correction and
        the largest cutoff (ghosts, bins) still include it, as in LAMMPS."""
        if not self.exclude:
            return cut
        cut = cut.copy()
        for i, j in self.exclude:
            if not (1 <= i <= self.ntypes and 1 <= j <= self.ntypes):
                raise MdgpuError("Invalid atom type in neighbor exclusion list")
            cut[i, j] = cut[j, i] = 0.0
        return cut

    def data_lines(self):
        """(section title, rows) for write_data: Pair Coeffs when the like pairs carry
        everything (no cross terms, the global cutoff), else PairIJ Coeffs, mixed."""
        nt = self.ntypes
        cross = bool(np.triu(self.setflag[1:, 1:], 1).any())
        own_cut = bool((np.diagonal(self.cut)[1:] != self.cut_global).any())
        if cross or own_cut:
            m, cut = self.mixed()
            rows = [((i, j), [m[name][i, j] for name in self.coeff_names] + [cut[i, j]])
                    for i in range(1, nt + 1) for j in range(i, nt + 1)]
            return f"PairIJ Coeffs # {self.style}", rows
        rows = [((t,), [self.values[name][t, t] for name in self.coeff_names]) for t in range(1, nt + 1)]
        return f"Pair Coeffs # {self.style}", rows


class EpsilonSigmaStyle(PairStyle):
    """Styles whose coefficients are LJ's epsilon and sigma, mixed by ``pair_modify mix`` (as
    LAMMPS's lj/cut family): the coefficient checks and the mixing rule they share."""

    coeff_names = ("epsilon", "sigma")

    def check(self, epsilon, sigma):
        if epsilon < 0.0:
            raise MdgpuError(f"epsilon must not be negative, got {epsilon}")
        if sigma <= 0.0:
            raise MdgpuError(f"sigma must be positive, got {sigma}")

    def mix_pair(self, i, j, v):
        eps, sig, cut = v["epsilon"], v["sigma"], self.cut
        return ((mix_energy(eps[i, i], eps[j, j], sig[i, i], sig[j, j], self.mix),
                 mix_distance(sig[i, i], sig[j, j], self.mix)),
                mix_distance(cut[i, i], cut[j, j], self.mix))

