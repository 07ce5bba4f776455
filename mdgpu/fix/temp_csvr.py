"""``fix ID GROUP temp/csvr TSTART TSTOP TDAMP SEED``: Bussi-Donadio-Parrinello canonical
velocity rescaling every step (end_of_step): the group's kinetic energy is resampled from the
canonical distribution with relaxation time Tdamp, and the energy exchanged is tallied as
ecouple (LAMMPS's fix temp/csvr energy).

The random numbers are LAMMPS's: one RanMars(SEED) generator (one MPI rank), one gaussian
and the sum of dof - 1 squared gaussians per step drawn as LAMMPS's FixTempCSVR::sumnoises
and gamdev do (a gamma deviate by products of uniforms below order 6, by rejection above),
so the factor, and the rows, are LAMMPS's. The generator state, the pending second gaussian
and the chain of the step live in one float64 scalar array on the backend and the whole step
is the scalar program :func:`csvr_step` (on cuda: one device thread), so nothing is read back.
"""
from __future__ import annotations

import math

import numpy as np
from numba.extending import register_jitable

from .. import parse
from ..backends.base import Values
from ..errors import MdgpuError
from ..random_mars import STATE_SIZE, RanMars, mars_gaussian, mars_uniform
from ..styles import fix_style
from ._rescale_thermostat import RescaleThermostat, thermostat_args

# Scalar layout: the RanMars state at 0..100 (its own layout), the gaussian's pending second
# deviate, then constants and the per-step values.
SAVE = STATE_SIZE  # SAVE flag, SAVE + 1 the saved deviate
TFACTOR, DOF, BOLTZ, DT_OVER_TAU, MVV, FACTOR, ENERGY = range(STATE_SIZE + 2, STATE_SIZE + 9)
SIZE = STATE_SIZE + 9
USAGE = "fix ID GROUP temp/csvr Tstart Tstop Tdamp seed"


def csvr_gamdev(s, ia):
    """A gamma deviate of integer order ``ia`` (LAMMPS's gamdev, Numerical Recipes' method)."""
    if ia < 1:
        return 0.0
    if ia < 6:
        x = 1.0
        for _ in range(ia):
            x *= mars_uniform(s)
        if x < 2.2250759805e-308:
            return 708.4  # keeps -log from overflowing
        return -math.log(x)
    am = ia - 1.0
    sq = math.sqrt(2.0 * am + 1.0)
    while True:
        while True:
            while True:
                v1 = mars_uniform(s)
                v2 = 2.0 * mars_uniform(s) - 1.0
                if v1 * v1 + v2 * v2 <= 1.0:
                    break
            y = v2 / v1
            x = sq * y + am
            if x > 0.0:
                break
        if am * math.log(x / am) - sq * y < -700.0 or v1 < 0.00001:
            continue  # start over without the acceptance draw (LAMMPS's restart)
        e = (1.0 + y * y) * math.exp(am * math.log(x / am) - sq * y)
        if not mars_uniform(s) > e:
            return x


def csvr_sumnoises(s, nn):
    """Sum of nn squared unit gaussians (LAMMPS's sumnoises)."""
    if nn == 0:
        return 0.0
    if nn == 1:
        rr = mars_gaussian(s, SAVE)
        return rr * rr
    if nn % 2 == 0:
        return 2.0 * csvr_gamdev(s, nn // 2)
    rr = mars_gaussian(s, SAVE)
    return 2.0 * csvr_gamdev(s, (nn - 1) // 2) + rr * rr


register_jitable(csvr_gamdev)
register_jitable(csvr_sumnoises)


def csvr_step(s, t_target, unused):
    """LAMMPS's FixTempCSVR::end_of_step + resamplekin on scalars: factor and energy."""
    s[FACTOR] = 1.0
    dof = s[DOF]
    if dof < 1.0:
        return
    efactor = 0.5 * dof * s[BOLTZ]
    ekin_old = s[MVV] * s[TFACTOR] * efactor
    ekin_new = t_target * efactor
    c1 = math.exp(-s[DT_OVER_TAU])
    c2 = (1.0 - c1) * ekin_new / ekin_old / dof
    r1 = mars_gaussian(s, SAVE)
    r2 = csvr_sumnoises(s, int(dof - 1.0))
    lamda = math.sqrt(c1 + c2 * (r1 * r1 + r2) + 2.0 * r1 * math.sqrt(c1 * c2))
    s[FACTOR] = lamda
    s[ENERGY] += ekin_old * (1.0 - lamda * lamda)


# the helpers the device variant of csvr_step inlines (backends/cuda/device_calls.with_device_calls)
csvr_step.device_calls = (mars_uniform, mars_gaussian, csvr_gamdev, csvr_sumnoises)


@fix_style("temp/csvr")
class FixTempCSVR(RescaleThermostat):
    programs = (csvr_step,)
    slots = (TFACTOR, DOF, BOLTZ, DT_OVER_TAU, MVV, FACTOR, ENERGY)
    temp_errors = ("Could not find fix_modify temperature ID {id}",
                   "Fix_modify temperature ID {id} does not compute temperature")
    temp_warning_groups = False

    def __init__(self, fix_id, group, bit, t_start, t_stop, t_period, seed):
        s = np.zeros(SIZE)
        s[:STATE_SIZE] = RanMars(seed).vec  # the generator persists across runs
        super().__init__(fix_id, group, bit, t_start, t_stop, t_period, Values(s))

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        t0, t1, damp = thermostat_args("temp/csvr", args, USAGE, nextra=1)
        seed = parse.integer(args[3], "random seed")
        if seed <= 0:
            raise MdgpuError("Illegal fix temp/csvr random seed: must be a positive integer")
        return cls(fix_id, group, bit, t0, t1, damp, seed)

    def compute_scalar(self, sim=None):
        """LAMMPS's f_ID: the cumulative energy exchanged with the bath (energy units)."""
        return self.ecouple()
