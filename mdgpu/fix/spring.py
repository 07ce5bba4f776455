"""``fix ID GROUP spring tether K X Y Z R0`` | ``couple GROUP2 K X Y Z R0``: a harmonic spring
on the group's centre of mass (unwrapped positions, LAMMPS's Group::xcm), applied after the
pair forces (post_force, and at set-up) as a per-mass force so the group's atoms accelerate
together. tether: to the point (X, Y, Z); couple: between the centres of mass of GROUP2 and
GROUP at separation (X, Y, Z) (GROUP2 - GROUP). NULL leaves a component free; R0 is the rest
length. Energy 0.5 K (r - R0)^2 is f_ID (compute_scalar), the spring force f_ID[1..4]
(compute_vector); neither enters pe (fix_modify energy is not modelled).

Group sums (mass m x) land in a float64 scalar array; :func:`spring_force` turns them into
per-mass forces there and the per-mass add reads them, so on cuda nothing is read back."""
from __future__ import annotations

import math

import numpy as np
from numba.extending import register_jitable

from .. import parse
from ..backends.base import Values
from ..errors import MdgpuError
from ..styles import fix_style
from .base import Fix

# Scalar layout.
(MASS1, MX1, MASS2, MX2, XC, FLAGS, KSPRING, R0, COUPLE, F1, F2, FTOTAL, ESPRING) = (
    0, 1, 4, 5, 8, 11, 14, 15, 16, 17, 20, 23, 27)
SIZE = 28
SMALL = 1.0e-10
USAGE = "fix ID GROUP spring tether K x y z R0 | couple group2 K x y z R0"


def _separation(s, k, m1, m2):
    """Component k of the spring vector: xcm - (x y z) (tether), xcm2 - xcm - (x y z) (couple);
    0 for a NULL component."""
    if s[FLAGS + k] == 0.0:
        return 0.0
    c1 = s[MX1 + k] / m1 if m1 > 0.0 else 0.0
    if s[COUPLE] != 0.0:
        c2 = s[MX2 + k] / m2 if m2 > 0.0 else 0.0
        return c2 - c1 - s[XC + k]
    return c1 - s[XC + k]


register_jitable(_separation)


def spring_force(s, a, b):
    """LAMMPS's FixSpring::spring_tether / spring_couple on scalars: F1 (per mass, added to
    group 1), F2 (per mass, group 2), FTOTAL (fx fy fz |f| signed), ESPRING."""
    m1, m2 = s[MASS1], s[MASS2]
    dx = _separation(s, 0, m1, m2)
    dy = _separation(s, 1, m1, m2)
    dz = _separation(s, 2, m1, m2)
    r = math.sqrt(dx * dx + dy * dy + dz * dz)
    r = max(r, SMALL)
    dr = r - s[R0]
    kk = s[KSPRING]
    fx, fy, fz = kk * dx * dr / r, kk * dy * dr / r, kk * dz * dr / r
    sign = 1.0 if s[COUPLE] != 0.0 else -1.0
    s[FTOTAL], s[FTOTAL + 1], s[FTOTAL + 2] = sign * fx, sign * fy, sign * fz
    ft = math.sqrt(fx * fx + fy * fy + fz * fz)
    s[FTOTAL + 3] = -ft if dr < 0.0 else ft
    s[ESPRING] = 0.5 * kk * dr * dr
    # group 1 gets -f (tether) or +f (couple), group 2 -f; per unit mass
    s[F1], s[F1 + 1], s[F1 + 2] = ((sign * fx / m1, sign * fy / m1, sign * fz / m1) if m1 > 0.0
                                   else (sign * fx, sign * fy, sign * fz))
    s[F2], s[F2 + 1], s[F2 + 2] = ((-(fx / m2), -(fy / m2), -(fz / m2)) if m2 > 0.0 else (-fx, -fy, -fz))


spring_force.device_calls = (_separation,)


@fix_style("spring")
class FixSpring(Fix):
    # fix_modify energy yes puts compute_scalar into pe (off by default, as LAMMPS)
    energy_global_flag = True
    thermo_energy = False
    extscalar = True
    extvector = True
    size_vector = 4
    programs = (spring_force,)

    def __init__(self, fix_id, group, bit, k, center, r0, group2=None):
        super().__init__(fix_id, group, bit)
        if r0 < 0.0:
            raise MdgpuError("R0 < 0 for fix spring command")
        self.k, self.center, self.r0, self.group2 = k, list(center), r0, group2
        self.bit2 = 0
        self.sc = Values(np.zeros(SIZE))

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        parse.check_args(args, 1, USAGE)
        mode = args[0]
        if mode not in ("tether", "couple"):
            raise MdgpuError(f"expected tether or couple (usage: {USAGE})")
        rest = args[1:] if mode == "tether" else args[2:]
        if len(rest) != 5 or (mode == "couple" and len(args) < 2):
            raise MdgpuError(f"fix spring {mode} takes {'K x y z R0' if mode == 'tether' else 'group2 K x y z R0'}"
                             f" (usage: {USAGE})")
        k = parse.finite(rest[0], "K")
        center = [None if w == "NULL" else parse.finite(w, f"spring {a}") for a, w in zip("xyz", rest[1:4])]
        r0 = parse.finite(rest[4], "R0")
        group2 = args[1] if mode == "couple" else None
        if group2 is not None and group2 == group:
            raise MdgpuError("Two groups cannot be the same in fix spring couple")
        return cls(fix_id, group, bit, k, center, r0, group2)

    def at_definition(self, sim, spacing):
        if self.group2 is not None:
            if not sim.groups.exists(self.group2):
                raise MdgpuError(f"Could not find fix spring couple group ID {self.group2}")
            self.bit2 = sim.groups.bit(self.group2)

    def setup(self, sim):
        s = np.array(self.sc.values(), dtype=np.float64)
        for d, c in enumerate(self.center):
            s[XC + d], s[FLAGS + d] = (0.0, 0.0) if c is None else (c, 1.0)
        s[KSPRING], s[R0], s[COUPLE] = self.k, self.r0, 1.0 if self.group2 is not None else 0.0
        be = sim.backend
        self.sc = be.scalars(s)
        be.group_reduce(sim.state, self.bit, "mass", self.sc, MASS1)
        if self.bit2:
            be.group_reduce(sim.state, self.bit2, "mass", self.sc, MASS2)
        self.post_force(sim)

    def post_force(self, sim):
        be, st, sc = sim.backend, sim.state, self.sc
        be.group_reduce(st, self.bit, "mx", sc, MX1)
        if self.bit2:
            be.group_reduce(st, self.bit2, "mx", sc, MX2)
        be.scalar_program(spring_force, sc)
        be.group_add_mass(st, self.bit, "f", sc, F1)
        if self.bit2:
            be.group_add_mass(st, self.bit2, "f", sc, F2)

    def compute_scalar(self, sim=None):
        """The spring energy (energy units)."""
        return float(self.sc.values()[ESPRING])

    def compute_vector(self, i, sim=None):
        """f_ID[i+1]: the spring force components and its signed magnitude (force units)."""
        return float(self.sc.values()[FTOTAL + i])
