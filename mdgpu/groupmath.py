"""Group quantities on host arrays, with LAMMPS's definitions (group.cpp, compute temp).

Used by the host backends' group primitives and by the ``velocity`` command, which works
between runs on the host state. Centre of mass and rotation use unwrapped positions
x + image * L. Units follow ``units`` (mdgpu.units.Units); lj by default.
"""
from __future__ import annotations

import numpy as np

from .units import LJ

# LAMMPS's Group::omega inverts the inertia tensor when its determinant exceeds this.
OMEGA_EPSILON = 1.0e-6


def temperature_dof(n: int, dimension: int = 3) -> int:
    """Degrees of freedom of n atoms with the centre-of-mass motion removed (compute temp)."""
    return dimension * n - dimension


def group_temperature(state, sel, units=LJ):
    """(T, dof) of the atoms in ``sel``: T = mvv2e sum m v^2 / (dof boltz), temperature units."""
    n = int(sel.sum())
    dof = temperature_dof(n, state.box.dimension)
    if dof <= 0:
        return 0.0, dof
    m = state.per_atom_mass()[sel]
    v = state.v[sel]
    # Not np.dot: a threaded BLAS call here fights the numba thread pool for the cores.
    mv2 = float((m * (v * v).sum(axis=1)).sum())
    return mv2 * (units.mvv2e / (dof * units.boltz)), dof


def omega_program(s, base, unused):
    """Angular velocity omega = I^-1 L as LAMMPS's Group::omega: the cofactor inverse when the
    determinant exceeds OMEGA_EPSILON; zero otherwise (where LAMMPS diagonalises instead).
    Layout from ``base``: L (3), inertia (xx, yy, zz, xy, yz, xz), omega (3, written).
    A scalar program (Backend.scalar_program): plain arithmetic, so it also runs on the device."""
    o = int(base)
    lx, ly, lz = s[o], s[o + 1], s[o + 2]
    ixx, iyy, izz, ixy, iyz, ixz = s[o + 3], s[o + 4], s[o + 5], s[o + 6], s[o + 7], s[o + 8]
    det = (ixx * iyy * izz + ixy * iyz * ixz + ixz * ixy * iyz
           - ixx * iyz * iyz - ixy * ixy * izz - ixz * iyy * ixz)
    s[o + 9] = s[o + 10] = s[o + 11] = 0.0
    if det > OMEGA_EPSILON:
        a00 = (iyy * izz - iyz * iyz) / det
        a01 = -(ixy * izz - ixz * iyz) / det
        a02 = (ixy * iyz - ixz * iyy) / det
        a10 = -(ixy * izz - iyz * ixz) / det
        a11 = (ixx * izz - ixz * ixz) / det
        a12 = -(ixx * iyz - ixz * ixy) / det
        a20 = (ixy * iyz - iyy * ixz) / det
        a21 = -(ixx * iyz - ixy * ixz) / det
        a22 = (ixx * iyy - ixy * ixy) / det
        s[o + 9] = a00 * lx + a01 * ly + a02 * lz
        s[o + 10] = a10 * lx + a11 * ly + a12 * lz
        s[o + 11] = a20 * lx + a21 * ly + a22 * lz


# Components of the kinetic-energy tensor in LAMMPS's order (xx yy zz xy xz yz).
KE_PAIRS = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))


def group_sums(state, sel, quantity, center=None):
    """Sum over the atoms in ``sel`` of one group quantity (see Backend.group_reduce)."""
    if quantity == "count":
        return np.array([float(sel.sum())])
    if quantity == "f":
        return state.f[sel].sum(axis=0)
    m = state.per_atom_mass()[sel]
    if quantity == "mass":
        return np.array([float(m.sum())])
    v = state.v[sel]
    if quantity == "mvv":
        return np.array([float((m * (v * v).sum(axis=1)).sum())])
    if quantity == "mv":
        return (v * m[:, None]).sum(axis=0)
    if quantity == "mvv6":
        # compute temp's vector order: m vx vx, m vy vy, m vz vz, m vx vy, m vx vz, m vy vz
        mv = v * m[:, None]
        return np.array([(mv[:, 0] * v[:, 0]).sum(), (mv[:, 1] * v[:, 1]).sum(), (mv[:, 2] * v[:, 2]).sum(),
                         (mv[:, 0] * v[:, 1]).sum(), (mv[:, 0] * v[:, 2]).sum(), (mv[:, 1] * v[:, 2]).sum()])
    if quantity == "ke_tensor":
        # sum m (v - c)_a (v - c)_b, xx yy zz xy xz yz (c: a velocity, compute temp/com's vcm)
        if center is not None:
            v = v - np.asarray(center, dtype=np.float64)
        return np.array([float((m * v[:, a] * v[:, b]).sum()) for a, b in KE_PAIRS])
    xu = state.unwrapped()[sel]
    if quantity == "mx":
        return (xu * m[:, None]).sum(axis=0)
    d = xu - np.asarray(center, dtype=np.float64)
    if quantity == "angmom":
        return (m[:, None] * np.cross(d, v)).sum(axis=0)
    if quantity == "inertia":
        dx, dy, dz = d[:, 0], d[:, 1], d[:, 2]
        return np.array([(m * (dy * dy + dz * dz)).sum(), (m * (dx * dx + dz * dz)).sum(),
                         (m * (dx * dx + dy * dy)).sum(), -(m * dx * dy).sum(), -(m * dy * dz).sum(),
                         -(m * dx * dz).sum()])
    raise ValueError(f"unknown group quantity {quantity!r}")


def zero_momentum(state, sel, dims=None) -> None:
    """Subtract the group's centre-of-mass velocity (the components flagged in ``dims``)."""
    mtot = group_sums(state, sel, "mass")[0]
    if mtot > 0.0:
        vcm = group_sums(state, sel, "mv") / mtot
        if dims is not None:
            vcm = vcm * np.asarray(dims, dtype=float)
        state.v[sel] -= vcm


def zero_rotation(state, sel) -> None:
    """Subtract the rigid rotation omega x (x_unwrapped - xcm) carrying the group's angular momentum."""
    mtot = group_sums(state, sel, "mass")[0]
    if mtot <= 0.0:
        return
    xcm = group_sums(state, sel, "mx") / mtot
    s = np.zeros(12)
    s[0:3] = group_sums(state, sel, "angmom", xcm)
    s[3:9] = group_sums(state, sel, "inertia", xcm)
    omega_program(s, 0, 0)
    omega = s[9:12]
    d = state.unwrapped()[sel] - xcm
    state.v[sel] = state.v[sel] - np.cross(omega, d)
