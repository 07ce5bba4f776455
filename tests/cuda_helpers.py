"""Shared set-up of the cuda backend tests: small LJ systems and a cpu-backend oracle.

The systems are kept small (<= 500 atoms) because the CUDA simulator runs every thread as
Python; ``cpu_forces``/``cuda_forces`` return forces in atom-id order, energy and virial.
"""
import numpy as np

# Re-exported to cuda_sim_cases.
from lj_systems import copy_state, evaluate, fcc, lj_params, make_state, random_gas  # noqa: F401
from mdgpu.backends import make_backend


A_LJ = 1.6796  # fcc lattice constant at LAMMPS in.lj's density 0.8442

# name: (builder(rng) -> (positions, box lengths), ntypes, params kwargs)
CASES = {
    # 4x4x4 fcc: L = 6.7 < 3 (rc + skin), two cells per side: image shifts, no minimum image
    "fcc_two_cells_per_side": (lambda r: (fcc((4, 4, 4), A_LJ, 0.08, r), [4 * A_LJ] * 3), 1, {}),
    # L = 1.68 < rc: one cell, every atom interacts with several images of itself and others
    "tiny_box_below_rc": (lambda r: (fcc((1, 1, 1), A_LJ, 0.05, r), [A_LJ] * 3), 1, {}),
    "non_cubic": (lambda r: (fcc((6, 2, 3), A_LJ, 0.07, r), [6 * A_LJ, 2 * A_LJ, 3 * A_LJ]), 1, {}),
    "gas_two_types_shift": (lambda r: (random_gas(r, 100, 9.0), [9.0] * 3), 2, {"shift": True}),
    "gas_three_types_cuts": (lambda r: (random_gas(r, 120, np.array([8.0, 9.5, 7.0])), [8.0, 9.5, 7.0]), 3,
                             {"per_pair_cut": True, "mix": "arithmetic"}),
}


def build_case(case):
    rng = np.random.default_rng(sum(map(ord, case)))
    builder, ntypes, kw = CASES[case]
    x, L = builder(rng)
    L = np.asarray(L, dtype=float)
    x = np.mod(x, L)
    types = rng.integers(1, ntypes + 1, len(x))
    return make_state(L, x, types, ntypes), lj_params(ntypes, **kw)


def cpu_forces(st, params, skin=0.3):
    return evaluate(make_backend("cpu"), st, params, skin)


EPS32 = float(np.finfo(np.float32).eps)


def pair_term_sums(st, params, skin=0.3):
    """Per atom, sums over its pairs (all images, r < rc) of the *magnitudes* of the LJ terms:
    force (lj1 r^-13 + lj2 r^-7), force times r / L_max-scaled position sensitivity, energy
    (lj3 r^-12 + lj4 r^-6) and virial (force magnitude times r). Rounding errors of a pair
    are bounded by multiples of these (not of the net values, which cancel), so the float32
    tolerances below are error budgets, not fitted numbers."""
    t = params.tables()
    x, types = st.x, st.types
    L = st.box.lengths
    n = len(x)
    reach = [int(np.ceil(t.cut_max / L[d])) for d in range(3)]
    F = np.zeros(n)
    Fpos = np.zeros(n)   # sum of (13 * force term) / r: sensitivity to a separation error
    E = 0.0
    Epos = 0.0
    W = 0.0
    Wpos = 0.0
    for a in range(-reach[0], reach[0] + 1):
        for b in range(-reach[1], reach[1] + 1):
            for c in range(-reach[2], reach[2] + 1):
                s = np.array([a, b, c]) * L
                d = x[:, None, :] - (x[None, :, :] + s)
                rsq = (d * d).sum(axis=2)
                if a == b == c == 0:
                    np.fill_diagonal(rsq, np.inf)
                ti, tj = types[:, None], types[None, :]
                inside = rsq < t.cutsq[ti, tj]
                r = np.sqrt(np.where(inside, rsq, 1.0))
                r6 = np.where(inside, r ** -6.0, 0.0)
                fterm = (t.coeff[ti, tj, 0] * r6 * r6 + t.coeff[ti, tj, 1] * r6) / r
                eterm = t.coeff[ti, tj, 2] * r6 * r6 + t.coeff[ti, tj, 3] * r6
                F += fterm.sum(axis=1)
                Fpos += (14.0 * fterm / r).sum(axis=1)
                E += 0.5 * eterm.sum()
                Epos += 0.5 * (13.0 * eterm / r).sum()
                W += 0.5 * (fterm * r).sum()
                Wpos += 0.5 * (14.0 * fterm).sum()
    return F, Fpos, E, Epos, W, Wpos


def float32_bounds(mode, st, params):
    """(per-atom force bound, energy bound, virial bound) of the rounding error of ``mode``
    against float64, from the error budget:
      mixed: separation rounded once to float32 (relative eps per component, 2 eps in r^2,
             times 7 through r^-14) plus ~10 float32 operations: <= 32 eps per pair term;
             accumulation in float64 (negligible).
      single: as mixed, plus positions stored in float32 (each coordinate off by <= eps L,
             a separation by <= 2 sqrt(3) eps L, amplified by the term's d ln/d r) and
             float32 accumulation over <= 128 terms per atom (<= 128 eps of the term sum).
    """
    F, Fpos, E, Epos, W, Wpos = pair_term_sums(st, params)
    if mode == "mixed":
        return 32 * EPS32 * F, 32 * EPS32 * E, 32 * EPS32 * W
    dpos = 2 * np.sqrt(3) * EPS32 * st.box.lengths.max()
    acc = 128 * EPS32
    return ((32 * EPS32 + acc) * F + dpos * Fpos, (32 * EPS32 + acc) * E + dpos * Epos,
            (32 * EPS32 + acc) * W + dpos * Wpos)


class Transfers:
    """Counts host<->device copies (to_device, copy_to_host, copy_to_device) while active."""

    def __init__(self, monkeypatch):
        self.n = 0
        from numba import cuda
        arr_type = type(cuda.device_array(1))
        for owner, name in ((cuda, "to_device"), (arr_type, "copy_to_host"), (arr_type, "copy_to_device")):
            orig = getattr(owner, name)

            def counted(*a, _orig=orig, **k):
                self.n += 1
                return _orig(*a, **k)
            monkeypatch.setattr(owner, name, counted)
