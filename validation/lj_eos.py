"""Equations of state of the full Lennard-Jones fluid (reduced units, epsilon = sigma = k = 1),
for the NPT literature check of validation/npt_long.py.

- JZG: Johnson, Zollweg and Gubbins, Mol. Phys. 78, 591 (1993), the modified Benedict-Webb-
  Rubin fit, pressure from their eq. (5) with the a_i, b_i of their tables 5 and 6 (the 32
  x_j of table 10, gamma = 3).
- KN: Kolafa and Nezbeda, Fluid Phase Equilib. 100, 1 (1994), eq. (30): a hard-sphere term
  with their BH diameter, the second-virial Gaussian term and the C_ij polynomial; the
  pressure is rho^2 da/drho + rho T, the derivative taken by a central difference.

The coefficients are the published numbers (as also carried by NIST's teqp library, which was
used to check the transcription). Neither fit is exact: their spread is reported beside the
simulation's error.
"""
from __future__ import annotations

import math

JZG_X = (0.8623085097507421, 2.976218765822098, -8.402230115796038, 0.1054136629203555,
         -0.8564583828174598, 1.582759470107601, 0.7639421948305453, 1.753173414312048,
         2.798291772190376e03, -4.8394220260857657e-2, 0.9963265197721935, -3.698000291272493e01,
         2.084012299434647e01, 8.305402124717285e01, -9.574799715203068e02, -1.477746229234994e02,
         6.398607852471505e01, 1.603993673294834e01, 6.805916615864377e01, -2.791293578795945e03,
         -6.245128304568454, -8.116836104958410e03, 1.488735559561229e01, -1.059346754655084e04,
         -1.131607632802822e02, -8.867771540418822e03, -3.986982844450543e01, -4.689270299917261e03,
         2.593535277438717e02, -2.694523589434903e03, -7.218487631550215e02, 1.721802063863269e02)
JZG_GAMMA = 3.0


def _jzg_ab(t):
    x = (0.0,) + JZG_X  # 1-based as in the paper
    a = (x[1] * t + x[2] * math.sqrt(t) + x[3] + x[4] / t + x[5] / t ** 2,
         x[6] * t + x[7] + x[8] / t + x[9] / t ** 2,
         x[10] * t + x[11] + x[12] / t,
         x[13],
         x[14] / t + x[15] / t ** 2,
         x[16] / t,
         x[17] / t + x[18] / t ** 2,
         x[19] / t ** 2)
    b = (x[20] / t ** 2 + x[21] / t ** 3,
         x[22] / t ** 2 + x[23] / t ** 4,
         x[24] / t ** 2 + x[25] / t ** 3,
         x[26] / t ** 2 + x[27] / t ** 4,
         x[28] / t ** 2 + x[29] / t ** 3,
         x[30] / t ** 2 + x[31] / t ** 3 + x[32] / t ** 4)
    return a, b


def pressure_jzg(rho, t):
    """JZG eq. (5): P = rho T + sum a_i rho^(i+1) + F sum b_i rho^(2i+1), F = exp(-gamma rho^2)."""
    a, b = _jzg_ab(t)
    f = math.exp(-JZG_GAMMA * rho * rho)
    p = rho * t
    for i, ai in enumerate(a, start=1):
        p += ai * rho ** (i + 1)
    for i, bi in enumerate(b, start=1):
        p += f * bi * rho ** (2 * i + 1)
    return p


def free_energy_jzg(rho, t):
    """JZG residual Helmholtz energy per particle (their eq. 6, G_i of table 7); used to check
    the pressure formula against its own density derivative."""
    a, b = _jzg_ab(t)
    f = math.exp(-JZG_GAMMA * rho * rho)
    g = [(1.0 - f) / (2.0 * JZG_GAMMA)]
    for i in range(2, 7):
        g.append(-(f * rho ** (2 * (i - 1)) - 2.0 * (i - 1) * g[-1]) / (2.0 * JZG_GAMMA))
    return sum(ai * rho ** i / i for i, ai in enumerate(a, start=1)) + sum(bi * gi for bi, gi in zip(b, g))


KN_D = ((-2, 0.011117524), (-1, -0.076383859), (0, 1.080142248), (1, 0.000693129))
KN_D_LN = -0.063920968
KN_B2 = ((-7, -0.58544978), (-6, 0.43102052), (-5, 0.87361369), (-4, -4.13749995),
         (-3, 2.90616279), (-2, -7.02181962), (0, 0.02459877))
KN_C = ((0, 2, 2.01546797), (0, 3, -28.17881636), (0, 4, 28.28313847), (0, 5, -10.42402873),
        (-1, 2, -19.58371655), (-1, 3, 75.62340289), (-1, 4, -120.70586598), (-1, 5, 93.92740328),
        (-1, 6, -27.37737354), (-2, 2, 29.34470520), (-2, 3, -112.3535693), (-2, 4, 170.64908980),
        (-2, 5, -123.06669187), (-2, 6, 34.42288969), (-4, 2, -13.37031968), (-4, 3, 65.38059570),
        (-4, 4, -115.09233113), (-4, 5, 88.91973082), (-4, 6, -25.62099890))
KN_GAMMA = 1.92907278


def free_energy_kn(rho, t):
    """Kolafa-Nezbeda residual Helmholtz energy per particle (epsilon units), eq. (30)."""
    d = KN_D_LN * math.log(t) + sum(c * t ** (i / 2.0) for i, c in KN_D)
    zeta = math.pi / 6.0 * rho * d ** 3
    ahs = t * (5.0 / 3.0 * math.log(1.0 - zeta) + zeta * (34.0 - 33.0 * zeta + 4.0 * zeta * zeta)
               / (6.0 * (1.0 - zeta) ** 2))
    db2 = sum(c * t ** (i / 2.0) for i, c in KN_B2)
    poly = sum(c * t ** (i / 2.0) * rho ** j for i, j, c in KN_C)
    return ahs + math.exp(-KN_GAMMA * rho * rho) * rho * t * db2 + poly


def pressure_from_free_energy(a, rho, t, h=1e-5):
    """P = rho T + rho^2 da/drho (central difference)."""
    return rho * t + rho * rho * (a(rho + h, t) - a(rho - h, t)) / (2.0 * h)


def pressure_kn(rho, t):
    return pressure_from_free_energy(free_energy_kn, rho, t)


def density_at(pressure, p, t, lo=0.55, hi=1.05, tol=1e-12):
    """The liquid density where ``pressure(rho, t) = p``, by bisection on [lo, hi]."""
    flo = pressure(lo, t) - p
    fhi = pressure(hi, t) - p
    if flo * fhi > 0.0:
        raise ValueError(f"no root of the EOS in [{lo}, {hi}] at T={t}, P={p}")
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        fm = pressure(mid, t) - p
        if fm * flo > 0.0:
            lo, flo = mid, fm
        else:
            hi = mid
    return 0.5 * (lo + hi)
