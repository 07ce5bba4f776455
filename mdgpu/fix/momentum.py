"""``fix ID GROUP momentum N [linear XFLAG YFLAG ZFLAG] [angular] [rescale]``: every N steps
remove the group's centre-of-mass motion (flagged components) and/or its angular momentum
(LAMMPS's group.cpp xcm, angmom, inertia, omega on unwrapped positions); ``rescale``
restores the kinetic energy afterwards.

Group sums land in a float64 scalar array on the backend; the scalar programs below turn
them into vcm, xcm, omega (groupmath.omega_program) and the rescale factor there, so on cuda nothing is read back.
"""
from __future__ import annotations

import math

import numpy as np

from .. import parse
from ..backends.base import Values
from ..errors import MdgpuError
from ..groupmath import omega_program
from ..styles import fix_style
from .base import Fix

# Scalar layout.
MASS, KE_OLD, KE_NEW, FACTOR = 0, 1, 2, 3
# ANGMOM, INERTIA, OMEGA consecutive (omega_program's layout); OMEGA, XCM adjacent
# (group_remove_rotation's).
FLAGS, MV, DV, MX, ANGMOM, INERTIA, OMEGA, XCM = 4, 7, 10, 13, 16, 19, 25, 28
SIZE = 31


def momentum_linear(s, a, b):
    """DV = -vcm on the flagged components (vcm = momentum / mass, LAMMPS's Group::vcm)."""
    mass = s[MASS]
    for d in range(3):
        vcm = s[MV + d] / mass if mass > 0.0 else 0.0
        s[DV + d] = -vcm if s[FLAGS + d] != 0.0 else 0.0


def momentum_xcm(s, a, b):
    mass = s[MASS]
    for d in range(3):
        s[XCM + d] = s[MX + d] / mass if mass > 0.0 else 0.0


def momentum_factor(s, a, b):
    s[FACTOR] = math.sqrt(s[KE_OLD] / s[KE_NEW]) if s[KE_NEW] != 0.0 else 1.0


@fix_style("momentum")
class FixMomentum(Fix):
    conserves_energy = False
    programs = (momentum_linear, momentum_xcm, omega_program, momentum_factor)

    def __init__(self, fix_id, group, bit, nevery, linear=None, angular=False, rescale=False):
        super().__init__(fix_id, group, bit)
        if nevery <= 0:
            raise MdgpuError("N must be a positive integer")
        self.nevery, self.linear, self.angular, self.rescale = nevery, linear, angular, rescale
        self.sc = Values(np.zeros(SIZE))

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        usage = "fix ID GROUP momentum N [linear XFLAG YFLAG ZFLAG] [angular] [rescale]"
        parse.check_args(args, 1, usage)
        n = parse.integer(args[0], "N")
        linear, angular, rescale = None, False, False
        k = 1
        while k < len(args):
            if args[k] == "linear":
                parse.check_args(args[k:], 4, usage)
                flags = [parse.integer(a, "linear flag") for a in args[k + 1:k + 4]]
                if any(f not in (0, 1) for f in flags):
                    raise MdgpuError("linear flags must be 0 or 1")
                linear = flags
                k += 4
            elif args[k] == "angular":
                angular = True
                k += 1
            elif args[k] == "rescale":
                rescale = True
                k += 1
            else:
                raise MdgpuError(f"unknown keyword {args[k]} (usage: {usage})")
        if linear is None and not angular:
            raise MdgpuError("fix momentum needs linear or angular")
        return cls(fix_id, group, bit, n, linear=linear, angular=angular, rescale=rescale)

    def setup(self, sim):
        s = np.zeros(SIZE)
        s[FLAGS:FLAGS + 3] = self.linear if self.linear is not None else 0
        self.sc = sim.backend.scalars(s)
        sim.backend.group_reduce(sim.state, self.bit, "mass", self.sc, MASS)

    def end_of_step(self, sim):
        be, st, sc, bit = sim.backend, sim.state, self.sc, self.bit
        if self.rescale:
            be.group_reduce(st, bit, "mvv", sc, KE_OLD)
        if self.linear is not None:
            be.group_reduce(st, bit, "mv", sc, MV)
            be.scalar_program(momentum_linear, sc)
            be.group_add(st, bit, "v", sc, DV)
        if self.angular:
            be.group_reduce(st, bit, "mx", sc, MX)
            be.scalar_program(momentum_xcm, sc)
            be.group_reduce(st, bit, "angmom", sc, ANGMOM, center=XCM)
            be.group_reduce(st, bit, "inertia", sc, INERTIA, center=XCM)
            be.scalar_program(omega_program, sc, ANGMOM)
            be.group_remove_rotation(st, bit, sc, OMEGA)
        if self.rescale:
            be.group_reduce(st, bit, "mvv", sc, KE_NEW)
            be.scalar_program(momentum_factor, sc)
            be.group_scale_v(st, bit, sc, FACTOR)
