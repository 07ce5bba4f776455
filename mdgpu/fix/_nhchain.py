"""The Nose-Hoover chain of LAMMPS's FixNH (nhc_temp_integrate, nhc_press_integrate and the
masses of setup), shared by fix nvt (fix/nvt.py) and fix npt/nph (fix/nh.py), whose scalar
layouts differ: plain functions on the fix's float64 scalar array ``s`` given a chain's slots,
called from the fixes' scalar programs (jitted on the host; on cuda inlined into the device
kernel through each program's ``device_calls``), so both fixes run one sequence of
floating-point operations.

A chain of m links: eta_dot at s[ed:ed+m+1] (the extra element stays 0), eta_dotdot at
s[edd:edd+m], eta_mass at s[em:em+m]; eta itself at s[e:e+m]. Energies in the run's units
(kT = boltz * T), times in its time unit (dt4 = dt/4, dt8 = dt/8, dthalf = dt/2).
"""
import math

from numba.extending import register_jitable


def chain_masses(s, em, m, mass0, kt, f2):
    """eta_mass: link 0 ``mass0`` (the caller's dof kT / f2), the others kT / f2."""
    s[em] = mass0
    for k in range(1, m):
        s[em + k] = kt / f2


def chain_forces(s, ed, edd, em, m, kt):
    """eta_dotdot of links 1.. from the link below: (Q eta_dot^2 - kT) / Q."""
    for k in range(1, m):
        s[edd + k] = (s[em + k - 1] * s[ed + k - 1] * s[ed + k - 1] - kt) / s[em + k]


def chain_down(s, ed, edd, m, ncfac, dt4, dt8, drag):
    """The first quarter of a sub-step: eta_dot from the top link down to link 0, each scaled
    by exp(-ncfac dt8 eta_dot of the link above), kicked by its eta_dotdot and dragged. Returns
    link 0's factor, which the last quarter (chain_up) applies again."""
    for k in range(m - 1, 0, -1):
        expfac = math.exp(-ncfac * dt8 * s[ed + k + 1])
        s[ed + k] *= expfac
        s[ed + k] += s[edd + k] * ncfac * dt4
        s[ed + k] *= drag
        s[ed + k] *= expfac
    expfac = math.exp(-ncfac * dt8 * s[ed + 1])
    s[ed] *= expfac
    s[ed] += s[edd] * ncfac * dt4
    s[ed] *= drag
    s[ed] *= expfac
    return expfac


def chain_up(s, ed, edd, em, m, ncfac, dt4, dt8, expfac, kt):
    """The last quarter: link 0 with its factor ``expfac``, then links 1.. upward, each with
    its eta_dotdot renewed from the link below."""
    s[ed] *= expfac
    s[ed] += s[edd] * ncfac * dt4
    s[ed] *= expfac
    for k in range(1, m):
        expfac = math.exp(-ncfac * dt8 * s[ed + k + 1])
        s[ed + k] *= expfac
        s[edd + k] = (s[em + k - 1] * s[ed + k - 1] * s[ed + k - 1] - kt) / s[em + k]
        s[ed + k] += s[edd + k] * ncfac * dt4
        s[ed + k] *= expfac


def temp_chain(s, e, m, nc, tdof, boltz, t_target, ke_target, tfreq, t_current, dthalf, dt4, dt8, drag):
    """nhc_temp_integrate on the chain at s[e:] (its slots as the module says, from e): the
    masses follow the (possibly ramped) target so the chain keeps its frequency, then ``nc``
    sub-steps. Returns (the temperature after the step, the step's velocity factor)."""
    ed, edd, em = e + m, e + 2 * m + 1, e + 3 * m + 1
    f2 = tfreq * tfreq
    chain_masses(s, em, m, tdof * boltz * t_target / f2, boltz * t_target, f2)
    kecurrent = tdof * boltz * t_current
    s[edd] = (kecurrent - ke_target) / s[em] if s[em] > 0.0 else 0.0
    ncfac = 1.0 / nc
    kt = boltz * t_target
    total = 1.0
    for _ in range(nc):
        expfac = chain_down(s, ed, edd, m, ncfac, dt4, dt8, drag)
        factor_eta = math.exp(-ncfac * dthalf * s[ed])
        total *= factor_eta
        t_current *= factor_eta * factor_eta
        kecurrent = tdof * boltz * t_current
        s[edd] = (kecurrent - ke_target) / s[em] if s[em] > 0.0 else 0.0
        for k in range(m):
            s[e + k] += ncfac * dthalf * s[ed + k]
        chain_up(s, ed, edd, em, m, ncfac, dt4, dt8, expfac, kt)
    return t_current, total


# in dependency order: a program's ``device_calls`` (device_calls.with_device_calls)
CHAIN_CALLS = (chain_masses, chain_forces, chain_down, chain_up, temp_chain)
for _fn in CHAIN_CALLS:
    register_jitable(_fn)
