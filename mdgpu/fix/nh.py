"""LAMMPS's FixNH barostat (Martyna-Tobias-Klein equations, Shinoda et al.'s splitting, the
order of fix_nh.cpp), shared by ``fix npt`` and ``fix nph``, on orthogonal and triclinic boxes:
``tri`` and ``xy xz yz`` barostat the tilts (pstyle TRICLINIC, six box degrees of freedom, the
shear terms of nh_v_press, remap's time-symmetric tilt update), and on a tilted box the tilts
follow their lengths unless ``scalexy/xz/yz no`` (LAMMPS's defaults).

Everything that evolves lives in one float64 scalar array on the backend (layout below) and is
advanced by scalar programs, one per LAMMPS routine (nhc_temp_integrate, nhc_press_integrate,
the pressure + couple, compute_press_target, nh_omega_dot, remap's box factors), so on cuda a
step reads nothing back: temperatures are group reductions into the array, the virial of the
step's forces is copied into it on the device (``Backend.virial_into``), the box dilation and
the atoms' lamda round trip run there (``Backend.box_dilate``), and the velocity factors are
read by the scale kernels from the array.

The temperature and pressure are those of the computes LAMMPS's fix creates (``ID_temp all
temp``, ``ID_press all pressure ID_temp``): group all, whatever the fix's group; the pressure
includes the pair tail correction. Refusals are LAMMPS's. ``flip yes`` (LAMMPS's default): on
a reneighbouring step a tilt beyond 0.6 of its length flips the box by one length
(pre_exchange, Backend.box_flip; on cuda the decision and the flip are made on the device
before each of its builds, CUDABackend.watch_flips, because the tilt lives there between host
syncs and the device decides which steps rebuild). The triclinic remap is Backend.box_remap
and group_shear_v on every backend, on cuda on the device; there the box and the scalars stay
on the device, so the per-step tilt checks (which read them) run on host backends only.
"""
from __future__ import annotations

import math

import numpy as np
from numba.extending import register_jitable

from .. import parse
from ..backends.base import Values, has_box_flip
from ..compute.base import Demand
from ..errors import MdgpuError, NotSupportedError
from ..flipmath import flip_tilts
from ._couple import COUPLES, couple_pressure
from ._couple import NONE as COUPLE_NONE, XY as COUPLE_XY, XYZ as COUPLE_XYZ, XZ as COUPLE_XZ, YZ as COUPLE_YZ
from ._nhchain import CHAIN_CALLS, chain_down, chain_forces, chain_masses, chain_up, temp_chain
from . import _temp_compute as tc
from .base import Fix, group_dof, half_dtf

ISO, ANISO, TRICLINIC = 0, 1, 2
TILTMAX = 1.5  # LAMMPS's per-step tilt limit (a fraction of a length)

# --- scalar layout (float64) ---------------------------------------------------------------
# Six-component blocks are in LAMMPS's Voigt order: xx yy zz yz xz xy (p_flag, omega, sigma,
# h0_inv, ...); on an orthogonal box the last three stay 0, which leaves every sum of the
# orthogonal formulas bit for bit as it was.
# constants written at set-up
(DIM, PSTYLE, PCOUPLE) = (0, 1, 2)
PFLAG, PSTART, PSTOP, PFREQ = 3, 9, 15, 21          # 6 each
(PFREQMAX, TSTAT, TSTART, TSTOP, TFREQ, M, MP, NCT, NCP, DTHALF, DT4, DT8, TDRAG, PDRAG, MTK,
 DEVIATORIC, PSTAT, BOLTZ, NKTV2P, MVV2E, TDOF, TFACTOR, NATOMS, PTAIL, VOL0) = range(27, 52)
H0INV = 52                                           # 6
(T0, PDIM, DTO) = (58, 59, 60)
# per-step state
(TCUR, TTARGET, KETARGET, FACTOR, PHYDRO) = range(61, 66)
PTARGET, PCUR, OMEGA, OMEGADOT, OMEGAMASS = 66, 72, 78, 84, 90   # 6 each
(MTK1, MTK2) = (96, 97)
SIGMA, FDEV = 98, 104                                           # 6 each
VFAC = 110                                                      # 3
# Backend.box_dilate's block: factors, fixed point, then the new lo and hi it writes back;
# TILT (yz xz xy) follows, so BOXLO..TILT+3 is the whole box for Backend.box_remap.
BOXF, FIXED, BOXLO, BOXHI, TILT = 113, 116, 119, 122, 125
SCALE = 128     # scaleyz scalexz scalexy (1 = the tilt follows the length it is relative to)
TILTERR = 131   # set when a remap tilted the box by more than TILTMAX lengths
MVV = 132
MVV6 = 133      # sum m v_a v_b: xx yy zz xy xz yz
VIR = 139       # pair virial of the last force evaluation, same order
TSCALAR = 145   # the temperature compute's scalar (fresh reduction), T units
PSCALAR = 146
PVEC = 147      # pressure tensor (pressure units), same order; PSCALAR the scalar pressure
CHAIN = 153     # eta[M] eta_dot[M+1] eta_dotdot[M] eta_mass[M] etap[MP] etap_dot[MP+1] etap_dotdot[MP] etap_mass[MP]


def _h(s):
    """LAMMPS's h of the box held in s: (lx, ly, lz, yz, xz, xy)."""
    return (s[BOXHI] - s[BOXLO], s[BOXHI + 1] - s[BOXLO + 1], s[BOXHI + 2] - s[BOXLO + 2],
            s[TILT], s[TILT + 1], s[TILT + 2])


def _volume(s):
    x = s[BOXHI] - s[BOXLO]
    y = s[BOXHI + 1] - s[BOXLO + 1]
    if s[DIM] > 2.5:
        return x * y * (s[BOXHI + 2] - s[BOXLO + 2])
    return x * y


# --- scalar programs (plain arithmetic: jitted on cpu, one-thread kernels on cuda) ----------

def nh_temperature(s, unused_a, unused_b):
    """compute temp's scalar from the reduced sum m v^2 (TSCALAR)."""
    s[TSCALAR] = s[MVV] * s[TFACTOR]


def nh_pressure(s, unused_a, unused_b):
    """compute pressure (scalar for iso, tensor otherwise) from TSCALAR / MVV6 and the virial
    with the tail term, then FixNH::couple into PCUR."""
    x = s[BOXHI] - s[BOXLO]
    y = s[BOXHI + 1] - s[BOXLO + 1]
    three = s[DIM] > 2.5
    if three:
        inv_volume = 1.0 / (x * y * (s[BOXHI + 2] - s[BOXLO + 2]))
    else:
        inv_volume = 1.0 / (x * y)
    tail = s[PTAIL] * inv_volume
    if int(s[PSTYLE]) == ISO:
        w0 = s[VIR] + tail
        w1 = s[VIR + 1] + tail
        if three:
            w2 = s[VIR + 2] + tail
            p = (s[TDOF] * s[BOLTZ] * s[TSCALAR] + w0 + w1 + w2) / 3.0 * inv_volume * s[NKTV2P]
        else:
            p = (s[TDOF] * s[BOLTZ] * s[TSCALAR] + w0 + w1) / 2.0 * inv_volume * s[NKTV2P]
        s[PSCALAR] = p
        s[PCUR] = s[PCUR + 1] = s[PCUR + 2] = p
        return
    for k in range(6):
        s[PVEC + k] = 0.0
    for k in range(6):
        if three or k == 0 or k == 1 or k == 3:
            w = s[VIR + k] + tail if k < 3 else s[VIR + k]
            s[PVEC + k] = (s[MVV6 + k] * s[MVV2E] + w) * inv_volume * s[NKTV2P]
    t0, t1, t2 = s[PVEC], s[PVEC + 1], s[PVEC + 2]
    s[PCUR], s[PCUR + 1], s[PCUR + 2] = couple_pressure(int(s[PCOUPLE]), t0, t1, t2)
    if int(s[PSTYLE]) == TRICLINIC:  # tensor xy xz yz -> Voigt yz xz xy
        s[PCUR + 3] = s[PVEC + 5]
        s[PCUR + 4] = s[PVEC + 4]
        s[PCUR + 5] = s[PVEC + 3]


def nh_temp_target(s, delta, unused):
    """compute_temp_target: the ramped target at run fraction ``delta``."""
    s[TTARGET] = s[TSTART] + delta * (s[TSTOP] - s[TSTART])
    s[KETARGET] = s[TDOF] * s[BOLTZ] * s[TTARGET]


def nh_press_target(s, delta, reset_h0):
    """compute_press_target (+ compute_sigma when deviatoric; ``reset_h0`` = 1 on nreset steps)."""
    ph = 0.0
    for i in range(3):
        if s[PFLAG + i] > 0.5:
            s[PTARGET + i] = s[PSTART + i] + delta * (s[PSTOP + i] - s[PSTART + i])
            ph += s[PTARGET + i]
    if s[PDIM] > 0.5:
        ph /= s[PDIM]
    s[PHYDRO] = ph
    if int(s[PSTYLE]) == TRICLINIC:
        for i in range(3, 6):
            s[PTARGET + i] = s[PSTART + i] + delta * (s[PSTOP + i] - s[PSTART + i])
    if s[DEVIATORIC] > 0.5:
        if reset_h0 > 0.5:
            h0, h1, h2, h3, h4, h5 = _h(s)
            s[VOL0] = h0 * h1 * h2 if s[DIM] > 2.5 else h0 * h1
            # Domain::set_global_box's h_inv
            s[H0INV], s[H0INV + 1], s[H0INV + 2] = 1.0 / h0, 1.0 / h1, 1.0 / h2
            s[H0INV + 3] = -h3 / (h1 * h2)
            s[H0INV + 4] = (h3 * h5 - h1 * h4) / (h0 * h1 * h2)
            s[H0INV + 5] = -h5 / (h0 * h1)
        _sigma(s, ph)


def _sigma(s, ph):
    """compute_sigma: the upper triangle of vol0 h0inv (p_target - p_hydro) h0inv^T, in
    LAMMPS's order of operations (on an orthogonal box the off-diagonal terms add zeros)."""
    v = s[VOL0]
    i0, i1, i2, i3, i4, i5 = s[H0INV], s[H0INV + 1], s[H0INV + 2], s[H0INV + 3], s[H0INV + 4], s[H0INV + 5]
    t0, t1, t2 = s[PTARGET] - ph, s[PTARGET + 1] - ph, s[PTARGET + 2] - ph
    t3, t4, t5 = s[PTARGET + 3], s[PTARGET + 4], s[PTARGET + 5]
    s[SIGMA] = v * (i0 * (t0 * i0 + t5 * i5 + t4 * i4) + i5 * (t5 * i0 + t1 * i5 + t3 * i4) +
                    i4 * (t4 * i0 + t3 * i5 + t2 * i4))
    s[SIGMA + 1] = v * (i1 * (t1 * i1 + t3 * i3) + i3 * (t3 * i1 + t2 * i3))
    s[SIGMA + 2] = v * (i2 * (t2 * i2))
    s[SIGMA + 3] = v * (i1 * (t3 * i2) + i3 * (t2 * i2))
    s[SIGMA + 4] = v * (i0 * (t4 * i2) + i5 * (t3 * i2) + i4 * (t2 * i2))
    s[SIGMA + 5] = v * (i0 * (t5 * i1 + t4 * i3) + i5 * (t1 * i1 + t3 * i3) + i4 * (t3 * i1 + t2 * i3))


def _deviatoric(s):
    """compute_deviatoric: the upper triangle of h sigma h^T into FDEV."""
    h0, h1, h2, h3, h4, h5 = _h(s)
    g0, g1, g2, g3, g4, g5 = s[SIGMA], s[SIGMA + 1], s[SIGMA + 2], s[SIGMA + 3], s[SIGMA + 4], s[SIGMA + 5]
    s[FDEV] = h0 * (g0 * h0 + g5 * h5 + g4 * h4) + h5 * (g5 * h0 + g1 * h5 + g3 * h4) + \
        h4 * (g4 * h0 + g3 * h5 + g2 * h4)
    s[FDEV + 1] = h1 * (g1 * h1 + g3 * h3) + h3 * (g3 * h1 + g2 * h3)
    s[FDEV + 2] = h2 * (g2 * h2)
    s[FDEV + 3] = h1 * (g3 * h2) + h3 * (g2 * h2)
    s[FDEV + 4] = h0 * (g4 * h2) + h5 * (g3 * h2) + h4 * (g2 * h2)
    s[FDEV + 5] = h0 * (g5 * h1 + g4 * h3) + h5 * (g1 * h1 + g3 * h3) + h4 * (g3 * h1 + g2 * h3)


def nh_omega_dot(s, unused_a, unused_b):
    """nh_omega_dot, then the factors nh_v_press applies (VFAC)."""
    x = s[BOXHI] - s[BOXLO]
    y = s[BOXHI + 1] - s[BOXLO + 1]
    if s[DIM] > 2.5:
        volume = x * y * (s[BOXHI + 2] - s[BOXLO + 2])
    else:
        volume = x * y
    dev = s[DEVIATORIC] > 0.5
    if dev:
        _deviatoric(s)
    mtk1 = 0.0
    if s[MTK] > 0.5:
        if int(s[PSTYLE]) == ISO:
            mtk1 = s[TDOF] * s[BOLTZ] * s[TCUR]
        else:
            for i in range(3):
                if s[PFLAG + i] > 0.5:
                    mtk1 += s[MVV6 + i] * s[MVV2E]
        mtk1 /= s[PDIM] * s[NATOMS]
    s[MTK1] = mtk1
    for i in range(3):
        if s[PFLAG + i] > 0.5:
            wm = s[OMEGAMASS + i]
            f_omega = (s[PCUR + i] - s[PHYDRO]) * volume / (wm * s[NKTV2P]) + mtk1 / wm
            if dev:
                f_omega -= s[FDEV + i] / (wm * s[NKTV2P])
            s[OMEGADOT + i] += f_omega * s[DTHALF]
            s[OMEGADOT + i] *= s[PDRAG]
    mtk2 = 0.0
    if s[MTK] > 0.5:
        for i in range(3):
            if s[PFLAG + i] > 0.5:
                mtk2 += s[OMEGADOT + i]
        if s[PDIM] > 0.5:
            mtk2 /= s[PDIM] * s[NATOMS]
    s[MTK2] = mtk2
    if int(s[PSTYLE]) == TRICLINIC:
        for i in range(3, 6):
            if s[PFLAG + i] > 0.5:
                wm = s[OMEGAMASS + i]
                f_omega = s[PCUR + i] * volume / (wm * s[NKTV2P])
                if dev:
                    f_omega -= s[FDEV + i] / (wm * s[NKTV2P])
                s[OMEGADOT + i] += f_omega * s[DTHALF]
                s[OMEGADOT + i] *= s[PDRAG]
    for i in range(3):
        s[VFAC + i] = math.exp(-s[DT4] * (s[OMEGADOT + i] + mtk2))


def nh_remap_factors(s, unused_a, unused_b):
    """remap's book-keeping omega += dto omega_dot and the per-dimension box factors."""
    for i in range(3):
        s[OMEGA + i] += s[DTO] * s[OMEGADOT + i]
    for i in range(3):
        s[BOXF + i] = math.exp(s[DTO] * s[OMEGADOT + i]) if s[PFLAG + i] > 0.5 else 1.0


def _tilt_half(s, dto, od, h0, h1, h2):
    """One half of remap's off-diagonal update (h_dot = omega_dot h, time-symmetric order);
    h0..h2 are the lengths before the step, as domain->h holds them until set_global_box."""
    dto2, dto4, dto8 = dto / 2.0, dto / 4.0, dto / 8.0
    if s[PFLAG + 4] > 0.5:
        expfac = math.exp(dto8 * od[0])
        s[TILT + 1] *= expfac
        s[TILT + 1] += dto4 * (od[5] * s[TILT] + od[4] * h2)
        s[TILT + 1] *= expfac
    if s[PFLAG + 3] > 0.5:
        expfac = math.exp(dto4 * od[1])
        s[TILT] *= expfac
        s[TILT] += dto2 * (od[3] * h2)
        s[TILT] *= expfac
    if s[PFLAG + 5] > 0.5:
        expfac = math.exp(dto4 * od[0])
        s[TILT + 2] *= expfac
        s[TILT + 2] += dto2 * (od[5] * h1)
        s[TILT + 2] *= expfac
    if s[PFLAG + 4] > 0.5:
        expfac = math.exp(dto8 * od[0])
        s[TILT + 1] *= expfac
        s[TILT + 1] += dto4 * (od[5] * s[TILT] + od[4] * h2)
        s[TILT + 1] *= expfac


def nh_remap_tri(s, unused_a, unused_b):
    """FixNH::remap's box update on a triclinic box: tilts (first half), lengths about the
    fixed point with the scalexy/xz/yz tilt scaling, tilts (second half), into BOXLO..TILT;
    TILTERR = 1 when a tilt exceeds TILTMAX lengths (LAMMPS's error)."""
    dto = s[DTO]
    for i in range(6):
        s[OMEGA + i] += dto * s[OMEGADOT + i]
    od = (s[OMEGADOT], s[OMEGADOT + 1], s[OMEGADOT + 2], s[OMEGADOT + 3], s[OMEGADOT + 4], s[OMEGADOT + 5])
    h0, h1, h2 = s[BOXHI] - s[BOXLO], s[BOXHI + 1] - s[BOXLO + 1], s[BOXHI + 2] - s[BOXLO + 2]
    tri = int(s[PSTYLE]) == TRICLINIC
    if tri:
        _tilt_half(s, dto, od, h0, h1, h2)
    for i in range(3):
        if s[PFLAG + i] > 0.5:
            expfac = math.exp(dto * od[i])
            fp = s[FIXED + i]
            s[BOXLO + i] = (s[BOXLO + i] - fp) * expfac + fp
            s[BOXHI + i] = (s[BOXHI + i] - fp) * expfac + fp
            if i == 1 and s[SCALE + 2] > 0.5:
                s[TILT + 2] *= expfac
            if i == 2:
                if s[SCALE + 1] > 0.5:
                    s[TILT + 1] *= expfac
                if s[SCALE] > 0.5:
                    s[TILT] *= expfac
    if tri:
        _tilt_half(s, dto, od, h0, h1, h2)
    xprd, yprd = s[BOXHI] - s[BOXLO], s[BOXHI + 1] - s[BOXLO + 1]
    yz, xz, xy = s[TILT], s[TILT + 1], s[TILT + 2]
    if yz < -TILTMAX * yprd or yz > TILTMAX * yprd or xz < -TILTMAX * xprd or xz > TILTMAX * xprd \
            or xy < -TILTMAX * xprd or xy > TILTMAX * xprd:
        s[TILTERR] = 1.0


def nhc_temp(s, final, unused):
    """nhc_temp_integrate (_nhchain.temp_chain); ``final`` = 1 after the second Verlet half,
    where the current temperature is the fresh reduction. The velocity factor of the step
    goes to FACTOR."""
    if final > 0.5:
        s[TCUR] = s[MVV] * s[TFACTOR]
    s[TCUR], s[FACTOR] = temp_chain(s, CHAIN, int(s[M]), int(s[NCT]), s[TDOF], s[BOLTZ], s[TTARGET], s[KETARGET],
                                    s[TFREQ], s[TCUR], s[DTHALF], s[DT4], s[DT8], s[TDRAG])


def nhc_press(s, unused_a, unused_b):
    """nhc_press_integrate: the barostat's own chain, scaling omega_dot."""
    m = int(s[M]) if s[TSTAT] > 0.5 else 0
    mp = int(s[MP])
    base = CHAIN + 4 * m + 1 if s[TSTAT] > 0.5 else CHAIN
    e, ed, edd, em = base, base + mp, base + 2 * mp + 1, base + 3 * mp + 1
    kt = s[BOLTZ] * s[TTARGET]
    dthalf, dt4, dt8, pdrag = s[DTHALF], s[DT4], s[DT8], s[PDRAG]
    kecurrent = 0.0
    pdof = 0
    for i in range(6):  # flags 3..5 are set only for pstyle TRICLINIC
        if s[PFLAG + i] > 0.5:
            kecurrent += s[OMEGAMASS + i] * s[OMEGADOT + i] * s[OMEGADOT + i]
            pdof += 1
    lkt_press = kt if int(s[PSTYLE]) == ISO else pdof * kt
    s[edd] = (kecurrent - lkt_press) / s[em]
    nc = int(s[NCP])
    ncfac = 1.0 / nc
    for _ in range(nc):
        expfac = chain_down(s, ed, edd, mp, ncfac, dt4, dt8, pdrag)
        for k in range(mp):
            s[e + k] += ncfac * dthalf * s[ed + k]
        factor_etap = math.exp(-ncfac * dthalf * s[ed])
        for i in range(6):
            if s[PFLAG + i] > 0.5:
                s[OMEGADOT + i] *= factor_etap
        kecurrent = 0.0
        for i in range(6):
            if s[PFLAG + i] > 0.5:
                kecurrent += s[OMEGAMASS + i] * s[OMEGADOT + i] * s[OMEGADOT + i]
        s[edd] = (kecurrent - lkt_press) / s[em]
        chain_up(s, ed, edd, em, mp, ncfac, dt4, dt8, expfac, kt)


def nh_setup_masses(s, unused_a, unused_b):
    """FixNH::setup's masses and initial chain forces (t_target already set)."""
    t_target = s[TTARGET]
    boltz = s[BOLTZ]
    m = int(s[M]) if s[TSTAT] > 0.5 else 0
    if s[TSTAT] > 0.5:
        ed, edd, em = CHAIN + m, CHAIN + 2 * m + 1, CHAIN + 3 * m + 1
        f2 = s[TFREQ] * s[TFREQ]
        chain_masses(s, em, m, s[TDOF] * boltz * t_target / f2, boltz * t_target, f2)
        chain_forces(s, ed, edd, em, m, boltz * t_target)
    if s[PSTAT] > 0.5:
        kt = boltz * t_target
        nkt = (s[NATOMS] + 1.0) * kt
        for i in range(6):
            if s[PFLAG + i] > 0.5:
                s[OMEGAMASS + i] = nkt / (s[PFREQ + i] * s[PFREQ + i])
        mp = int(s[MP])
        if mp > 0:
            base = CHAIN + 4 * m + 1 if s[TSTAT] > 0.5 else CHAIN
            ed, edd, em = base + mp, base + 2 * mp + 1, base + 3 * mp + 1
            fm2 = s[PFREQMAX] * s[PFREQMAX]
            chain_masses(s, em, mp, boltz * t_target / fm2, boltz * t_target, fm2)
            chain_forces(s, ed, edd, em, mp, boltz * t_target)


# helpers called from the programs: jit-callable where the programs are compiled
for _helper in (_h, _sigma, _deviatoric, _tilt_half):
    register_jitable(_helper)

PROGRAMS = (nh_temperature, nh_pressure, nh_temp_target, nh_press_target, nh_omega_dot,
            nh_remap_factors, nh_remap_tri, nhc_temp, nhc_press, nh_setup_masses)


for _program in (nhc_temp, nhc_press, nh_setup_masses):
    _program.device_calls = CHAIN_CALLS
nh_pressure.device_calls = (couple_pressure,)


def _size(mtchain, mpchain):
    return CHAIN + 4 * mtchain + 1 + 4 * mpchain + 1


class FixNH(Fix):
    """Nose-Hoover thermostat and/or MTK barostat as LAMMPS's FixNH (``fix npt`` / ``fix nph``)."""

    time_integrate = True
    box_change = True
    programs = PROGRAMS
    tstat_style = True  # npt: the temp keyword is required; nph: refused
    can_flip = False  # LAMMPS's pre_exchange_flag, set at the fix command (at_definition)

    def __init__(self, fix_id, group, bit, opts):
        super().__init__(fix_id, group, bit)
        self.o = opts
        self.tstat = opts["tstat"]
        self.mtchain = opts["tchain"] if self.tstat else 0
        self.mpchain = opts["pchain"]
        self.sc = Values(np.zeros(_size(self.mtchain, self.mpchain)))
        self._defined = False
        self.vol0 = 0.0
        self.t0 = 0.0

    # --- parsing: LAMMPS's keywords and refusals ---------------------------------------------
    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        style = cls.style
        # six-component lists in Voigt order (xx yy zz yz xz xy); scale_ops: the keywords that
        # set or clear scaleyz/scalexz/scalexy, in order, applied over the box's defaults
        o = {"tstat": False, "pcouple": COUPLE_NONE, "p_start": [0.0] * 6, "p_stop": [0.0] * 6,
             "p_period": [0.0] * 6, "p_flag": [0] * 6, "deviatoric": False, "drag": 0.0,
             "dilate": "all", "tchain": 3, "pchain": 3, "mtk": True, "tloop": 1, "ploop": 1,
             "nreset": 0, "fixedpoint": None, "ptemp": None, "t": (0.0, 0.0, 0.0), "iso_seen": None,
             "z_keyword": False, "scale_ops": [], "flip": True}
        k = 0
        n = len(args)

        def need(count, key):
            if k + count > n:
                raise MdgpuError(f"Illegal fix {style} command: missing argument(s) for {key}")

        while k < n:
            key = args[k]
            if key == "temp":
                need(4, key)
                t0, t1, tp = (parse.finite(a, "fix temp argument") for a in args[k + 1:k + 4])
                # the words of the LAMMPS the tests run against (22 Jul 2025)
                if t0 <= 0.0 or t1 <= 0.0:
                    raise MdgpuError(f"Target temperature for fix {style} cannot be 0.0")
                if tp <= 0.0:
                    raise MdgpuError(f"Fix {style} damping parameters must be > 0.0")
                o["tstat"], o["t"] = True, (t0, t1, tp)
                k += 4
            elif key in ("iso", "aniso"):
                need(4, key)
                vals = [parse.finite(a, f"fix {style} {key} argument") for a in args[k + 1:k + 4]]
                o["pcouple"] = COUPLE_XYZ if key == "iso" else COUPLE_NONE
                for d in range(3):
                    o["p_start"][d], o["p_stop"][d], o["p_period"][d] = vals
                    o["p_flag"][d] = 1
                o["iso_seen"] = key
                k += 4
            elif key == "tri":
                need(4, key)
                vals = [parse.finite(a, f"fix {style} {key} argument") for a in args[k + 1:k + 4]]
                o["pcouple"] = COUPLE_NONE
                o["scale_ops"].append(("all", 0))
                for d in range(6):
                    o["p_start"][d], o["p_stop"][d] = (vals[0], vals[1]) if d < 3 else (0.0, 0.0)
                    o["p_period"][d] = vals[2]
                    o["p_flag"][d] = 1
                o["iso_seen"] = key
                k += 4
            elif key in ("yz", "xz", "xy"):
                need(4, key)
                d = {"yz": 3, "xz": 4, "xy": 5}[key]
                vals = [parse.finite(a, f"fix {style} {key} argument") for a in args[k + 1:k + 4]]
                o["p_start"][d], o["p_stop"][d], o["p_period"][d] = vals
                o["p_flag"][d] = 1
                o["deviatoric"] = True
                o["scale_ops"].append((d, 0))
                o["z_keyword"] = o["z_keyword"] or key != "xy"
                k += 4
            elif key in ("x", "y", "z"):
                need(4, key)
                d = "xyz".index(key)
                vals = [parse.finite(a, f"fix {style} {key} argument") for a in args[k + 1:k + 4]]
                o["p_start"][d], o["p_stop"][d], o["p_period"][d] = vals
                o["p_flag"][d] = 1
                o["deviatoric"] = True
                o["z_keyword"] = o["z_keyword"] or key == "z"
                k += 4
            elif key in ("scaleyz", "scalexz", "scalexy"):
                need(2, key)
                o["scale_ops"].append(({"scaleyz": 3, "scalexz": 4, "scalexy": 5}[key],
                                       int(parse.yesno(args[k + 1], key))))
                k += 2
            elif key == "flip":
                need(2, key)
                o["flip"] = parse.logical(args[k + 1])
                k += 2
            elif key == "couple":
                need(2, key)
                if args[k + 1] not in COUPLES:
                    raise MdgpuError(f"Illegal fix {style} couple option: {args[k + 1]}")
                o["pcouple"] = COUPLES[args[k + 1]]
                k += 2
            elif key == "drag":
                need(2, key)
                o["drag"] = parse.finite(args[k + 1], "drag")
                if o["drag"] < 0.0:
                    raise MdgpuError(f"Invalid fix {style} drag argument: {args[k + 1]}")
                k += 2
            elif key == "ptemp":
                need(2, key)
                o["ptemp"] = parse.finite(args[k + 1], "ptemp")
                if o["ptemp"] <= 0.0:
                    raise MdgpuError(f"Invalid fix {style} ptemp argument: {args[k + 1]}")
                k += 2
            elif key == "dilate":
                need(2, key)
                o["dilate"] = args[k + 1]
                k += 2
            elif key in ("tchain", "pchain", "tloop", "ploop", "nreset"):
                need(2, key)
                v = parse.integer(args[k + 1], key)
                low = 1 if key == "tchain" else 0
                if v < low:
                    raise MdgpuError(f"Invalid fix {style} {key} argument: {v}")
                o[key] = v
                k += 2
            elif key == "mtk":
                need(2, key)
                o["mtk"] = parse.yesno(args[k + 1], "mtk")
                k += 2
            elif key == "fixedpoint":
                need(4, key)
                o["fixedpoint"] = [parse.finite(a, "fixedpoint") for a in args[k + 1:k + 4]]
                k += 4
            elif key in ("update", "disc", "isochoric"):
                raise NotSupportedError(f"fix {style} keyword {key} is not supported by mdgpu")
            else:
                raise MdgpuError(f"Unknown fix {style} keyword: {key}")
        if o["tloop"] < 1 or o["ploop"] < 1:
            # LAMMPS accepts 0 and then divides by it; refuse instead of producing NaN
            raise MdgpuError(f"fix {style} tloop and ploop must be at least 1")
        if cls.tstat_style and not o["tstat"]:
            raise MdgpuError(f"Temperature control must be used with fix {style}")
        if not cls.tstat_style and o["tstat"]:
            raise MdgpuError(f"Temperature control can not be used with fix {style}")
        if not any(o["p_flag"]):
            raise MdgpuError(f"Pressure control must be used with fix {style}")
        if o["tstat"] and o["ptemp"] is not None:
            raise MdgpuError(f"Thermostat in fix {style} is incompatible with ptemp command")
        return cls(fix_id, group, bit, o)

    def at_definition(self, sim, spacing=None):
        """LAMMPS's checks at the fix command (dimension, periodicity, couple consistency) and
        its default fixed point, the box centre now."""
        o, style = self.o, self.style
        box = sim.state.box
        dim = box.dimension
        pf, ps, pe, pp = o["p_flag"], o["p_start"], o["p_stop"], o["p_period"]
        if dim == 2 and o["z_keyword"]:
            raise MdgpuError(f"Invalid fix {style} command for a 2d simulation")
        if dim == 2:
            # iso, aniso and tri control x, y (and xy) only in 2-D
            for d in (2, 3, 4):
                ps[d] = pe[d] = pp[d] = 0.0
                pf[d] = 0
        # FixNH's constructor: tilt factors scale with their box length when the box is
        # tilted there, unless a keyword said otherwise (applied in the script's order)
        per = box.periodic
        scale = [0, 0, 0, 0, 0, 0]
        scale[5] = int(per[1] and box.xy != 0.0)
        if per[2] and dim == 3:
            scale[3] = int(box.yz != 0.0)
            scale[4] = int(box.xz != 0.0)
        for which, val in o["scale_ops"]:
            for d in ((3, 4, 5) if which == "all" else (which,)):
                scale[d] = val
        self.scale = scale
        # LAMMPS's pre_exchange_flag: flips are looked for only when the barostat moves a
        # tilt or the box was tilted when the fix was defined
        self.can_flip = bool(o["flip"] and (pf[3] or pf[4] or pf[5] or box.yz != 0.0 or box.xz != 0.0
                                            or box.xy != 0.0))
        if dim == 2 and (pf[2] or pf[3] or pf[4]):
            raise MdgpuError(f"Invalid fix {style} command for a 2d simulation")
        pc = o["pcouple"]
        if dim == 2 and pc in (COUPLE_YZ, COUPLE_XZ):
            raise MdgpuError(f"Invalid fix {style} command for a 2d simulation")
        if dim == 2 and (scale[4] or scale[3]):
            raise MdgpuError(f"Invalid fix {style} command for a 2d simulation")
        if (pc == COUPLE_XYZ and (not pf[0] or not pf[1])) or (pc == COUPLE_XYZ and dim == 3 and not pf[2]) \
                or (pc == COUPLE_XY and (not pf[0] or not pf[1])) or (pc == COUPLE_YZ and (not pf[1] or not pf[2])) \
                or (pc == COUPLE_XZ and (not pf[0] or not pf[2])):
            raise MdgpuError(f"Invalid fix {style} command pressure settings")
        for d in range(3):
            if pf[d] and not box.periodic[d]:
                raise MdgpuError(f"Cannot use fix {style} on a non-periodic {'xyz'[d]} dimension")
        # a tilt is barostatted only if its second dimension is periodic
        for d, second in ((3, 2), (4, 2), (5, 1)):
            if pf[d] and not per[second]:
                raise MdgpuError(f"Cannot use fix {style} on a 2nd non-periodic dimension")
        for d, name, second in ((3, "yz", 2), (4, "xz", 2), (5, "xy", 1)):
            if scale[d] and not per[second]:
                raise MdgpuError(f"Cannot use fix {style} with {name} scaling when {'xyz'[second]} is "
                                 "non-periodic dimension")
        for d, name in ((3, "yz"), (4, "xz"), (5, "xy")):
            if pf[d] and scale[d]:
                raise MdgpuError(f"Cannot use fix {style} with both {name} dynamics and {name} scaling")
        if not box.triclinic and (pf[3] or pf[4] or pf[5]):
            raise MdgpuError(f"Can not specify Pxy/Pxz/Pyz in fix {style} with non-triclinic box")

        def differ(a, b):
            return ps[a] != ps[b] or pe[a] != pe[b] or pp[a] != pp[b]
        if (pc == COUPLE_XYZ and dim == 3 and (differ(0, 1) or differ(0, 2))) \
                or (pc == COUPLE_XYZ and dim == 2 and differ(0, 1)) or (pc == COUPLE_XY and differ(0, 1)) \
                or (pc == COUPLE_YZ and differ(1, 2)) or (pc == COUPLE_XZ and differ(0, 2)):
            raise MdgpuError(f"Invalid fix {style} pressure settings")
        if any(pf[d] and pp[d] <= 0.0 for d in range(6)):
            raise MdgpuError(f"Fix {style} damping parameters must be > 0.0")
        if o["dilate"] != "all":
            if not sim.groups.exists(o["dilate"]):
                raise MdgpuError(f"Fix {style} dilate group ID {o['dilate']} does not exist")
        if pf[3] or pf[4] or pf[5]:
            self.pstyle = TRICLINIC
        else:
            self.pstyle = ISO if (pc == COUPLE_XYZ or (dim == 2 and pc == COUPLE_XY)) else ANISO
        if o["fixedpoint"] is None:
            self.fixedpoint = [0.5 * (float(box.lo[d]) + float(box.hi[d])) for d in range(3)]
        else:
            self.fixedpoint = list(o["fixedpoint"])
        self._defined = True

    # --- fix_modify temp / press: LAMMPS's FixNH::modify_param -------------------------------
    def box_params(self):
        """The box parameters (x y z yz xz xy) the barostat changes (LAMMPS's box_change)."""
        return tuple(bool(f) for f in self.o["p_flag"][:6])

    def modify_temp(self, sim, cid):
        """fix_modify ID temp CID: the thermostat's temperature and the kinetic part of the
        barostat's pressure (LAMMPS resets its pressure compute's temperature to CID)."""
        tc.modify_temp(self, sim, cid, "Could not find fix_modify temperature ID {id}",
                       "Fix_modify temperature ID {id} does not compute temperature",
                       "Temperature for fix modify is not for group all", lambda c: c.group != "all")
        press = getattr(sim, "computes", {}).get(getattr(self, "id_press", None))
        if press is not None:
            press.reset_extra_compute_fix(cid)

    def modify_press(self, sim, pid):
        """fix_modify ID press PID: the barostat's pressure from compute PID."""
        comp = getattr(sim, "computes", {}).get(pid)
        if comp is None:
            raise MdgpuError(f"Could not find fix_modify pressure ID {pid}")
        if not getattr(comp, "pressflag", False):
            raise MdgpuError(f"Fix_modify pressure ID {pid} does not compute pressure")
        self.id_press = pid

    def _pressure_check(self, sim, temp):
        """The pressure compute of fix_modify press, as far as the barostat models it: the full
        pressure (ke, pair, fix virial) whose temperature is the
        fix_modify temp compute."""
        pid = getattr(self, "id_press", None)
        if pid is None:
            return
        comp = sim.computes.get(pid)
        if comp is None:
            raise MdgpuError(f"Pressure ID {pid} for fix {self.id} does not exist")
        full = getattr(comp, "keflag", False) and getattr(comp, "pairflag", False) and getattr(comp, "fixflag", False)
        ptemp = sim.computes.get(getattr(comp, "id_temp", None) or "")
        same = temp is not None and ptemp is temp
        if not (full and same) or any(getattr(f, "thermo_virial", False) for f in sim.fixes):
            raise NotSupportedError(f"fix_modify press of fix {self.style} with a pressure compute other than "
                                    "the full pressure of the fix's temperature is not supported by mdgpu")

    # --- run set-up ------------------------------------------------------------------------------
    def demand_at(self, sim, step):
        return Demand(virial=True)  # the barostat reads the pressure on every step

    def _delta(self, sim):
        delta = float(sim.step - sim.begin_step)
        if delta != 0.0:
            delta /= sim.end_step - sim.begin_step
        return delta

    def setup(self, sim):
        if sim.state.box.triclinic and not hasattr(sim.backend, "box_remap"):
            raise NotSupportedError(f"fix {self.style} in a triclinic box is not supported on the "
                                    f"{sim.backend.name} backend yet")
        if not self._defined:
            self.at_definition(sim)
        if sim.state.box.triclinic and self.can_flip and not sim.backend.scalars([0.0]).on_host \
                and not hasattr(sim.backend, "watch_flips"):
            # the flip threshold is watched on the host box, which a device barostat leaves stale
            raise NotSupportedError(f"fix {self.style} flip yes in a triclinic box is not supported on the "
                                    f"{sim.backend.name} backend yet; use flip no")
        o, st, be = self.o, sim.state, sim.backend
        u, dt = sim.units, sim.dt
        box = st.box
        dim = box.dimension
        natoms, tdof, tfactor = group_dof(sim, 1)  # the fix's temperature compute is group all
        self.temperature = comp = tc.temperature(self, sim)
        self._pressure_check(sim, comp)
        if comp is not None:
            # the compute's T goes to MVV as it is (TFACTOR 1), its dof to TDOF; its tensor
            # (bias removed, weighted) to MVV6
            tdof, tfactor = comp.dof, 1.0
            w = comp.tensor_weights()
            self._tensor_flags = float(sum(1 << k for k in range(6) if w[k] != 0.0))
            if getattr(comp, "tempbias", False) and self.pstyle != ISO:
                raise NotSupportedError(f"fix {self.style} aniso/tri with a biased temperature compute "
                                        "(fix_modify temp) is not supported by mdgpu")
        if tdof <= 0:
            raise MdgpuError(f"fix {self.id} {self.style}: no degrees of freedom")
        pf = o["p_flag"]
        freq = [1.0 / o["p_period"][d] if pf[d] else 0.0 for d in range(6)]
        pfreq_max = max(freq[:6] if self.pstyle == TRICLINIC else freq[:3])
        self.tri = bool(box.triclinic)
        self.dilate_bit = 1 if o["dilate"] == "all" else sim.groups.bit(o["dilate"])
        lo = [float(v) for v in box.lo]
        hi = [float(v) for v in box.hi]
        self.base = core = _size(self.mtchain, self.mpchain)
        s = np.array(self.sc.values(), dtype=np.float64)
        if len(s) < core:
            s = np.zeros(core)
        s = tc.with_scratch(s, core, comp)
        if self.vol0 == 0.0:
            xprd, yprd, zprd = hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]
            self.vol0 = xprd * yprd * zprd if dim == 3 else xprd * yprd
            s[H0INV:H0INV + 6] = box.h_inv
        t_start, t_stop, t_period = o["t"]
        consts = {
            DIM: dim, PSTYLE: self.pstyle, PCOUPLE: o["pcouple"], PFREQMAX: pfreq_max,
            TSTAT: 1.0 if self.tstat else 0.0, TSTART: t_start, TSTOP: t_stop,
            TFREQ: 1.0 / t_period if self.tstat else 0.0, M: self.mtchain, MP: self.mpchain,
            NCT: o["tloop"], NCP: o["ploop"], DTHALF: 0.5 * dt, DT4: 0.25 * dt, DT8: 0.125 * dt,
            DTO: 0.5 * dt,
            TDRAG: (1.0 - (dt * (1.0 / t_period) * o["drag"] / o["tloop"])) if self.tstat else 1.0,
            PDRAG: 1.0 - (dt * pfreq_max * o["drag"] / o["ploop"]),
            MTK: 1.0 if o["mtk"] else 0.0, DEVIATORIC: 1.0 if o["deviatoric"] else 0.0, PSTAT: 1.0,
            BOLTZ: u.boltz, NKTV2P: u.nktv2p, MVV2E: u.mvv2e, TDOF: tdof, TFACTOR: tfactor,
            NATOMS: st.natoms, PTAIL: float(getattr(sim.tables, "ptail", 0.0)), VOL0: self.vol0,
            PDIM: float(sum(pf[:3])),
        }
        for key, val in consts.items():
            s[key] = val
        s[PFLAG:PFLAG + 6] = pf
        s[PSTART:PSTART + 6] = o["p_start"]
        s[PSTOP:PSTOP + 6] = o["p_stop"]
        s[PFREQ:PFREQ + 6] = freq
        s[FIXED:FIXED + 3] = self.fixedpoint
        s[BOXLO:BOXLO + 3] = lo
        s[BOXHI:BOXHI + 3] = hi
        s[TILT:TILT + 3] = (box.yz, box.xz, box.xy)
        s[SCALE:SCALE + 3] = self.scale[3:6]
        s[TILTERR] = 0.0
        self.sc = be.scalars(s)
        self._reduce_temperature(sim)
        be.scalar_program(nh_temperature, self.sc)
        delta = self._delta(sim)
        if self.tstat:
            be.scalar_program(nh_temp_target, self.sc, delta)
            t_target = None
        else:
            if self.t0 == 0.0:
                if o["ptemp"] is not None:
                    self.t0 = o["ptemp"]
                else:
                    self.t0 = float(self.sc.values()[TSCALAR])
                    if self.t0 < 1.0e-6:
                        raise MdgpuError("Current temperature too close to zero, consider using ptemp keyword")
            t_target = self.t0
        # t_current = the temperature at set-up; TTARGET for nph = t0.
        s = np.array(self.sc.values())
        s[TCUR] = s[TSCALAR]
        if t_target is not None:
            s[TTARGET] = t_target
        self.sc = be.scalars(s)
        be.scalar_program(nh_press_target, self.sc, delta, self._reset_h0(sim))
        be.virial_into(st, self.sc, VIR)
        be.scalar_program(nh_pressure, self.sc)
        be.scalar_program(nh_setup_masses, self.sc)
        if self.can_flip and self.tri and not self.sc.on_host:
            # the tilt lives on the device between host syncs, and the device decides the
            # rebuilds: the backend makes pre_exchange's flip decision there (watch_flips)
            be.watch_flips(self.sc, BOXLO)

    def _reset_h0(self, sim):
        n = self.o["nreset"]
        return 1.0 if (n > 0 and (sim.step - sim.begin_step) % n == 0) else 0.0

    def _reduce_temperature(self, sim):
        be = sim.backend
        comp = getattr(self, "temperature", None)
        if comp is not None:
            tc.reduce_temperature(comp, sim, self.sc, self.base, MVV)
            if comp.dof_changes and self.sc.on_host:  # LAMMPS takes the dof with every temperature
                self.sc.data[TDOF] = comp.dof
            if self.pstyle != ISO:
                comp.tensor_into(sim, self.sc, self.base)
                be.scalar_program(nh_take_tensor, self.sc, self.base, self._tensor_flags)
            return
        be.group_reduce(sim.state, 1, "mvv", self.sc, MVV)
        if self.pstyle != ISO:
            be.group_reduce(sim.state, 1, "mvv6", self.sc, MVV6)

    def _scale(self, sim):
        """nh_v_temp: v *= factor over the group, a compute's bias removed and restored."""
        comp = getattr(self, "temperature", None)
        if comp is None:
            sim.backend.group_scale_v(sim.state, self.bit, self.sc, FACTOR)
        else:
            comp.scale_v(sim, self.bit, self.sc, FACTOR, self.base)

    # --- the step -----------------------------------------------------------------------------
    def initial_integrate(self, sim):
        be, st, sc = sim.backend, sim.state, self.sc
        delta = self._delta(sim)
        if self.mpchain:
            be.scalar_program(nhc_press, sc)
        if self.tstat:
            be.scalar_program(nh_temp_target, sc, delta)
            be.scalar_program(nhc_temp, sc, 0.0)
            self._scale(sim)
        self._reduce_temperature(sim)
        be.scalar_program(nh_temperature, sc)
        be.scalar_program(nh_pressure, sc)
        be.scalar_program(nh_press_target, sc, delta, self._reset_h0(sim))
        be.scalar_program(nh_omega_dot, sc)
        self._v_press(sim)
        dtf = half_dtf(sim)
        be.final_integrate(st, dtf, self.bit)  # nve_v: v += dtf f / m
        self._remap(sim)
        be.initial_integrate(st, sim.dt, 0.0, self.bit)  # nve_x: x += dt v
        self._remap(sim)

    def _v_press(self, sim):
        """nh_v_press: v *= factor, the shear terms of a triclinic barostat, v *= factor."""
        be, st, sc = sim.backend, sim.state, self.sc
        comp = getattr(self, "temperature", None)
        if comp is not None and getattr(comp, "tempbias", False):
            # LAMMPS's BIAS branch: the bias removed around both factors (iso: one factor)
            comp.scale_v(sim, self.bit, sc, VFAC, self.base)
            comp.scale_v(sim, self.bit, sc, VFAC, self.base)
            return
        be.group_scale_v3(st, self.bit, sc, VFAC)
        if self.pstyle == TRICLINIC:
            be.group_shear_v(st, self.bit, sc, OMEGADOT, 0.5 * sim.dt)
        be.group_scale_v3(st, self.bit, sc, VFAC)

    def _remap(self, sim):
        be = sim.backend
        if self.tri:
            be.scalar_program(nh_remap_tri, self.sc)
            be.box_remap(sim.state, self.dilate_bit, self.sc, BOXLO)
            if self.sc.on_host:  # on cuda the scalars and the box stay on the device
                self._check_tilt(sim)
            return
        be.scalar_program(nh_remap_factors, self.sc)
        be.box_dilate(sim.state, self.dilate_bit, self.sc, BOXF, tuple(bool(f) for f in self.o["p_flag"][:3]))

    def _check_tilt(self, sim):
        """LAMMPS's per-step tilt limit; on a backend without Backend.box_flip, a refusal
        once a tilt passes the flip threshold (LAMMPS would flip at the next reneighbouring)."""
        s = self.sc.values()
        if s[TILTERR] > 0.5:
            raise MdgpuError("Fix npt/nph has tilted box too far in one step - periodic cell is too far "
                             "from equilibrium state")
        if not self.can_flip or has_box_flip(sim.backend):
            return
        if any(_flips(sim.state.box)[0]):
            raise NotSupportedError(f"fix {self.style} flipping a tilted box is not supported on the "
                                    f"{sim.backend.name} backend yet (the tilt passed 0.6 box lengths; use flip no)")

    # --- another fix's box change (fix deform on the dimensions the barostat leaves) ----------
    def takes_box(self, sim):
        """Whether a box change of another fix goes through this barostat's box (take_box):
        once set up, always. The barostat's pressure and omega_dot read the volume of its own
        copy of the box, and on a tilted box its remap starts from it, which must hold the
        other fix's change as LAMMPS's read domain's box; on cuda the device box is the
        barostat's between syncs and the host's lengths lag it."""
        return getattr(self, "tri", None) is not None

    def take_box(self, sim, bit, lo, hi, tilt, which):
        """Fix deform's end_of_step with this barostat: the dimensions ``which`` (x y z yz xz
        xy) take ``lo``/``hi``/``tilt`` (yz xz xy) in the barostat's box, the others keep its
        values (the host box lags them on cuda), and the box becomes it with the atoms of
        group ``bit`` remapped (Backend.box_remap, on the device on cuda)."""
        st = sim.state
        pairs = []
        for i in range(3):
            if which[i]:
                pairs += [(BOXLO + i, float(lo[i])), (BOXHI + i, float(hi[i]))]
        for k in range(3):
            if which[3 + k]:
                pairs.append((TILT + k, float(tilt[k])))
        self._write_box(sim, pairs)
        sim.backend.box_remap(st, bit, self.sc, BOXLO)
        box = st.box  # the host box takes the other fix's values (it owns them)
        for i in range(3):
            if which[i]:
                box.lo[i], box.hi[i] = float(lo[i]), float(hi[i])
        if which[3]:
            box.yz = float(tilt[0])
        if which[4]:
            box.xz = float(tilt[1])
        if which[5]:
            box.xy = float(tilt[2])

    def take_tilt(self, sim, tilt):
        """Another fix flipped the box (fix deform's pre_exchange): the barostat's tilts follow."""
        self._write_box(sim, [(TILT + k, float(tilt[k])) for k in range(3)])

    def _write_box(self, sim, pairs):
        if self.sc.on_host:
            for slot, value in pairs:
                self.sc.data[slot] = value
            return
        for slot, value in pairs:  # one-thread launches: the box stays on the device
            sim.backend.scalar_program(nh_set_slot, self.sc, float(slot), value)

    def pre_exchange(self, sim):
        """LAMMPS's FixNH::pre_exchange on a reneighbouring step: a tilt beyond (0.5 +
        DELTAFLIP) of its length (the margin keeps an oscillating tilt from flipping back at
        once) flips the box by one length (Backend.box_flip); the barostat's own copy of the
        tilts follows."""
        if not (self.can_flip and getattr(self, "tri", False)) or not self.sc.on_host:
            return  # (a device backend flips at its builds: watch_flips)
        st = sim.state
        flips, tilt = _flips(st.box)
        if not any(flips):
            return
        sim.backend.box_flip(st, flips, tilt)
        if self.sc.on_host:
            self.sc.data[TILT:TILT + 3] = tilt
        else:
            s = np.array(self.sc.values())
            s[TILT:TILT + 3] = tilt
            self.sc = sim.backend.scalars(s)

    def final_integrate(self, sim):
        be, st, sc = sim.backend, sim.state, self.sc
        be.final_integrate(st, half_dtf(sim), self.bit)
        self._v_press(sim)
        self._reduce_temperature(sim)
        be.scalar_program(nh_temperature, sc)
        # t_current = the fresh temperature (tdof fixed at set-up)
        be.virial_into(st, sc, VIR)
        be.scalar_program(nh_pressure, sc)
        be.scalar_program(_take_tcur, sc)
        be.scalar_program(nh_omega_dot, sc)
        if self.tstat:
            be.scalar_program(nhc_temp, sc, 1.0)
            self._scale(sim)
        if self.mpchain:
            be.scalar_program(nhc_press, sc)

    # --- thermo ----------------------------------------------------------------------------------
    def ecouple(self):
        """FixNH::compute_scalar: chain, barostat kinetic + PV work, barostat chain, strain."""
        s = self.sc.values()
        kt = s[BOLTZ] * s[TTARGET]
        energy = 0.0
        m, mp = self.mtchain, self.mpchain
        if self.tstat:
            e, ed, em = CHAIN, CHAIN + m, CHAIN + 3 * m + 1
            energy += s[KETARGET] * s[e] + 0.5 * s[em] * s[ed] * s[ed]
            for k in range(1, m):
                energy += kt * s[e + k] + 0.5 * s[em + k] * s[ed + k] * s[ed + k]
        volume = _volume(s)
        lkt_press = 0.0
        for i in range(3):
            if s[PFLAG + i] > 0.5:
                energy += 0.5 * s[OMEGADOT + i] * s[OMEGADOT + i] * s[OMEGAMASS + i] + \
                    s[PHYDRO] * (volume - s[VOL0]) / (s[PDIM] * s[NKTV2P])
                lkt_press += kt
        for i in range(3, 6):  # flagged only for pstyle TRICLINIC
            if s[PFLAG + i] > 0.5:
                energy += 0.5 * s[OMEGADOT + i] * s[OMEGADOT + i] * s[OMEGAMASS + i]
                lkt_press += kt
        if mp:
            base = CHAIN + 4 * m + 1 if self.tstat else CHAIN
            e, ed, em = base, base + mp, base + 3 * mp + 1
            energy += lkt_press * s[e] + 0.5 * s[em] * s[ed] * s[ed]
            for k in range(1, mp):
                energy += kt * s[e + k] + 0.5 * s[em + k] * s[ed + k] * s[ed + k]
        if s[DEVIATORIC] > 0.5:  # compute_strain_energy: 0.5 Tr(sigma h h^T)
            h0, h1, h2, h3, h4, h5 = _h(s)
            g = [s[SIGMA + i] for i in range(6)]
            d0 = g[0] * (h0 * h0 + h5 * h5 + h4 * h4) + g[5] * (h1 * h5 + h3 * h4) + g[4] * (h2 * h4)
            d1 = g[5] * (h5 * h1 + h4 * h3) + g[1] * (h1 * h1 + h3 * h3) + g[3] * (h2 * h3)
            d2 = g[4] * (h4 * h2) + g[3] * (h3 * h2) + g[2] * (h2 * h2)
            energy += 0.5 * (d0 + d1 + d2) / s[NKTV2P]
        return float(energy)


def _flips(box):
    """((flipxy, flipxz, flipyz), (yz, xz, xy) after the flip) of FixNH::pre_exchange on the
    host box (mdgpu.flipmath.flip_tilts, the device's nh_flip decides with it too)."""
    L, per = box.lengths, box.periodic
    fxy, fxz, fyz, yz, xz, xy = flip_tilts(float(L[0]), float(L[1]), float(box.yz), float(box.xz),
                                           float(box.xy), per[0], per[1])
    return (fxy, fxz, fyz), (yz, xz, xy)


def _take_tcur(s, unused_a, unused_b):
    """final_integrate's t_current = temperature->compute_scalar()."""
    s[TCUR] = s[TSCALAR]


def nh_set_slot(s, slot, value):
    """s[slot] = value (take_box: another fix's box value into the barostat's box)."""
    s[int(slot)] = value


def nh_take_tensor(s, base, flags):
    """MVV6 = a temperature compute's tensor at s[base+1:base+7] (xx yy zz xy xz yz), the
    components whose bit of ``flags`` is clear zero (temp/partial's weights)."""
    b = int(base) + 1
    f = int(flags)
    for k in range(6):
        s[MVV6 + k] = s[b + k] if (f >> k) & 1 else 0.0


FixNH.programs = PROGRAMS + (_take_tcur, nh_set_slot, nh_take_tensor)
