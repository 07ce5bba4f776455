"""``fix ID GROUP deform N parameter style args ... [remap x|v|none] [flip yes|no]
[units lattice|box]``: change the box size and shape every N steps, as LAMMPS's fix deform.

Parameters x y z take final lo hi | delta dlo dhi | scale f | vel V | erate R | trate R |
volume | wiggle A Tp | variable v_len v_rate; tilts xy xz yz take final | delta | vel |
erate | trate | wiggle | variable (one value or two). Defaults as LAMMPS: remap x, flip yes,
units lattice (final, delta, vel, wiggle lengths scaled by the lattice spacings; for a tilt
the spacing of its first dimension).

The box is host data (float64, set from the start/stop values the fix computes on the
host), so the step needs no read-back on any backend: the backend's ``box_set`` gives the
box to the device and, with remap x, maps the group's atoms through lamda coordinates of
the old box to the new one (LAMMPS's x2lamda / lamda2x). With remap v the atoms stay where
they are and the box's streaming rate ``h_rate`` (LAMMPS's domain->h_rate, h_ratelo) is
left on the Box: a wrap through a periodic face then adds it to the velocity (State.wrap),
and compute temp/deform and fix nvt/sllod read it.

Flip (LAMMPS's ``flip yes``): once a tilt target passes half its box length (xy, xz of x, yz of
y) end_of_step plans the flip (the tilt moves by one length; a yz flip moves xz by xy; a
non-periodic x or y never flips) and forces a reneighbouring at the next step, whose
pre_exchange gives the box the flipped tilts, changes the image flags and remaps the atoms
into the new box (Backend.box_flip, on cuda a device kernel). ``flip no`` goes on with the
large tilt, as LAMMPS does.
"""
from __future__ import annotations

import math

import numpy as np

from .. import parse
from ..backends.base import has_box_flip
from ..errors import MdgpuError, NotSupportedError
from ..styles import fix_style
from .base import Fix

NONE, FINAL, DELTA, SCALE, VEL, ERATE, TRATE, VOLUME, WIGGLE, VARIABLE = range(10)
ONE_FROM_ONE, ONE_FROM_TWO, TWO_FROM_ONE = range(3)
LENGTH_STYLES = {"final": (FINAL, 2), "delta": (DELTA, 2), "scale": (SCALE, 1), "vel": (VEL, 1),
                 "erate": (ERATE, 1), "trate": (TRATE, 1), "volume": (VOLUME, 0), "wiggle": (WIGGLE, 2),
                 "variable": (VARIABLE, 2)}
TILT_STYLES = {"final": (FINAL, 1), "delta": (DELTA, 1), "vel": (VEL, 1), "erate": (ERATE, 1),
               "trate": (TRATE, 1), "wiggle": (WIGGLE, 2), "variable": (VARIABLE, 2)}
# LAMMPS's set[] order: x y z, then yz xz xy (the order of h)
INDEX = {"x": 0, "y": 1, "z": 2, "yz": 3, "xz": 4, "xy": 5}
TWOPI = 2.0 * math.pi


class _Set:
    """One dimension's settings and its start/stop/target values (LAMMPS's Set)."""

    def __init__(self):
        self.style = NONE
        self.values = ()
        self.lo_start = self.hi_start = self.lo_stop = self.hi_stop = 0.0
        self.lo_target = self.hi_target = 0.0
        self.lo_initial = self.hi_initial = self.vol_initial = self.vol_start = 0.0
        self.tilt_initial = self.tilt_start = self.tilt_stop = self.tilt_target = 0.0
        self.tilt_min = self.tilt_max = 0.0
        self.substyle, self.fixed, self.dynamic1, self.dynamic2 = 0, 0, 0, 0
        self.hvar = self.hratevar = None


def _tilt(box, i):
    return (box.yz, box.xz, box.xy)[i - 3]


@fix_style("deform")
class FixDeform(Fix):
    box_change = True
    # LAMMPS's restart_pbc: with remap v or none the fix moves atoms against the box
    REMAPS = ("x", "v", "none")
    flip, next_reneighbor = False, -1

    def __init__(self, fix_id, group, bit, nevery, sets, remap="x", flip=True, box_units=False):
        super().__init__(fix_id, group, bit)
        self.nevery = nevery
        self.set = sets
        self.remap, self.flipflag, self.box_units = remap, flip, box_units
        # LAMMPS's flip state: a flip planned at end_of_step, done at the next step's
        # pre_exchange, whose reneighbouring next_reneighbor forces
        self.flip, self.next_reneighbor = False, -1
        self._flips, self._tilt_flip = (0, 0, 0), (0.0, 0.0, 0.0)
        self._scaled = box_units

    # --- parsing --------------------------------------------------------------------------
    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        if not args:
            raise MdgpuError("Illegal fix deform command: missing argument(s)")
        nevery = parse.integer(args[0], "N")
        if nevery <= 0:
            raise MdgpuError("Fix deform Nevery must be > 0")
        sets = [_Set() for _ in range(6)]
        k = 1
        n = len(args)
        while k < n and args[k] in INDEX:
            i = INDEX[args[k]]
            if k + 2 > n:
                raise MdgpuError("Illegal fix deform command: missing argument(s)")
            table = LENGTH_STYLES if i < 3 else TILT_STYLES
            word = args[k + 1]
            if word not in table:
                raise MdgpuError(f"Illegal fix deform command argument: {word}")
            style, count = table[word]
            if k + 2 + count > n:
                raise MdgpuError(f"Illegal fix deform {word} command: missing argument(s)")
            words = args[k + 2:k + 2 + count]
            s = sets[i]
            s.style = style
            if style == VARIABLE:
                for w in words:
                    if not w.startswith("v_"):
                        raise MdgpuError(f"Illegal fix deform variable name {w}")
                s.hvar, s.hratevar = words[0][2:], words[1][2:]
            else:
                s.values = [parse.number(w) for w in words]
            if style == WIGGLE and s.values[1] <= 0.0:
                raise MdgpuError("Illegal fix deform wiggle period, must be positive")
            k += 2 + count
        remap, flip, box_units = "x", True, False
        while k < n:
            key = args[k]
            if key not in ("remap", "flip", "units"):
                raise MdgpuError(f"Unknown fix deform keyword: {key}")
            if k + 2 > n:
                raise MdgpuError(f"Illegal fix deform {key} command: missing argument(s)")
            val = args[k + 1]
            if key == "remap":
                if val not in cls.REMAPS:
                    raise MdgpuError(f"Illegal fix deform remap command: {val}")
                remap = val
            elif key == "flip":
                flip = parse.logical(val)
            else:
                if val not in ("lattice", "box"):
                    raise MdgpuError(f"Illegal fix deform units command: {val}")
                box_units = val == "box"
            k += 2
        _link_volumes(sets)
        return cls(fix_id, group, bit, nevery, sets, remap, flip, box_units)

    def at_definition(self, sim, spacing):
        """LAMMPS's checks at the fix command, the lattice scaling and the initial box."""
        box = sim.state.box
        sets = self.set
        if any(s.style for s in sets[3:]) and not box.triclinic:
            raise MdgpuError("Fix deform tilt factors require triclinic box")
        shrink = [any(f in "sm" for f in b) for b in box.boundary]
        if any(sets[i].style and shrink[i] for i in range(3)):
            raise MdgpuError("Cannot use fix deform on a shrink-wrapped boundary")
        if (sets[3].style and shrink[2]) or (sets[4].style and shrink[2]) or (sets[5].style and shrink[1]):
            raise MdgpuError("Cannot use fix deform tilt on a shrink-wrapped 2nd dim")
        if not self._scaled:
            sc = [float(spacing[d]) for d in (0, 1, 2, 1, 0, 0)]
            for i, s in enumerate(sets):
                if s.style in (FINAL, DELTA, VEL):
                    s.values = [v * sc[i] for v in s.values]
                elif s.style == WIGGLE:
                    s.values = [s.values[0] * sc[i], s.values[1]]
            self._scaled = True
        vol = _volume(box)
        for i in range(3):
            sets[i].lo_initial, sets[i].hi_initial = float(box.lo[i]), float(box.hi[i])
            sets[i].vol_initial = vol
        for i in range(3, 6):
            sets[i].tilt_initial = float(_tilt(box, i))
        self._defined = True

    def box_params(self):
        """The box parameters (x y z yz xz xy) the fix changes (LAMMPS's dimflag)."""
        return tuple(s.style != NONE for s in self.set)

    # --- run set-up: LAMMPS's FixDeform::init ----------------------------------------------------
    def setup(self, sim):
        self.prepare(sim)

    def setup_pre_exchange(self, sim):
        """LAMMPS sets h_rate in FixDeform::init, before the set-up's pbc(): an atom that the
        set-up build wraps through a face (one that crossed it in an earlier run without
        fix deform) takes the streaming rate with it under remap v, as in LAMMPS."""
        self.prepare(sim)

    def prepare(self, sim):
        """Start/stop values and the constant rates for this run (once per run set-up; fix
        nvt/sllod calls it first so its set-up sees the rates)."""
        token = (sim.begin_step, sim.end_step, sim.step, id(sim.state))
        if getattr(self, "_prepared", None) == token:
            return
        self._prepared = token
        if not getattr(self, "_defined", False):  # built from Python: no fix command ran
            self.at_definition(sim, (1.0, 1.0, 1.0))
        if sum(1 for f in sim.fixes if getattr(f, "style", "") == "deform") > 1:
            raise MdgpuError("More than one fix deform")
        box = sim.state.box
        sets = self.set
        for s in sets:
            for name in (s.hvar, s.hratevar):
                if name is None:
                    continue
                vs = sim.variables
                if vs is None or not vs.exists(name):
                    raise MdgpuError(f"Variable name {name} for fix deform does not exist")
                if not vs.is_equal_style(name):
                    raise MdgpuError(f"Variable {name} for fix deform is invalid style")
        delt = (sim.end_step - sim.begin_step) * sim.dt
        first = sim.step == sim.begin_step
        vol = _volume(box)
        for i in range(3):
            s = sets[i]
            if first:
                s.lo_start, s.hi_start, s.vol_start = float(box.lo[i]), float(box.hi[i]), vol
            else:
                s.lo_start, s.hi_start, s.vol_start = s.lo_initial, s.hi_initial, s.vol_initial
            v = s.values
            if s.style == FINAL:
                s.lo_stop, s.hi_stop = v[0], v[1]
            elif s.style == DELTA:
                s.lo_stop, s.hi_stop = s.lo_start + v[0], s.hi_start + v[1]
            elif s.style == SCALE:
                shift = 0.5 * v[0] * (s.hi_start - s.lo_start)
                s.lo_stop = 0.5 * (s.lo_start + s.hi_start) - shift
                s.hi_stop = 0.5 * (s.lo_start + s.hi_start) + shift
            elif s.style == VEL:
                s.lo_stop = s.lo_start - 0.5 * delt * v[0]
                s.hi_stop = s.hi_start + 0.5 * delt * v[0]
            elif s.style == ERATE:
                shift = 0.5 * delt * v[0] * (s.hi_start - s.lo_start)
                s.lo_stop, s.hi_stop = s.lo_start - shift, s.hi_start + shift
                if s.hi_stop <= s.lo_stop:
                    raise MdgpuError("Final box dimension due to fix deform is < 0.0")
            elif s.style == TRATE:
                shift = 0.5 * ((s.hi_start - s.lo_start) * math.exp(v[0] * delt))
                s.lo_stop = 0.5 * (s.lo_start + s.hi_start) - shift
                s.hi_stop = 0.5 * (s.lo_start + s.hi_start) + shift
            elif s.style == WIGGLE:
                shift = 0.5 * v[0] * math.sin(TWOPI * delt / v[1])
                s.lo_stop, s.hi_stop = s.lo_start - shift, s.hi_start + shift
        for i in range(3, 6):
            s = sets[i]
            s.tilt_start = float(_tilt(box, i)) if first else s.tilt_initial
            v = s.values
            if s.style == FINAL:
                s.tilt_stop = v[0]
            elif s.style == DELTA:
                s.tilt_stop = s.tilt_start + v[0]
            elif s.style == VEL:
                s.tilt_stop = s.tilt_start + delt * v[0]
            elif s.style == ERATE:
                other = 2 if i in (3, 4) else 1
                s.tilt_stop = s.tilt_start + delt * v[0] * (sets[other].hi_start - sets[other].lo_start)
            elif s.style == TRATE:
                s.tilt_stop = s.tilt_start * math.exp(v[0] * delt)
            elif s.style == WIGGLE:
                s.tilt_stop = s.tilt_start + v[0] * math.sin(TWOPI * delt / v[1])
                # the extrema the oscillation reaches during the run
                a = abs(v[0])
                if delt < 0.25 * v[1]:
                    s.tilt_min = s.tilt_start
                    s.tilt_max = s.tilt_start + a * math.sin(TWOPI * delt / v[1])
                elif delt < 0.5 * v[1]:
                    s.tilt_min, s.tilt_max = s.tilt_start, s.tilt_start + a
                elif delt < 0.75 * v[1]:
                    s.tilt_min = s.tilt_start - a * math.sin(TWOPI * delt / v[1])
                    s.tilt_max = s.tilt_start + a
                else:
                    s.tilt_min, s.tilt_max = s.tilt_start - a, s.tilt_start + a
        for i in range(3, 6):
            if sets[i].style == TRATE and sets[i].tilt_start == 0.0:
                raise MdgpuError("Cannot use fix deform trate on a box with zero tilt")
        if sets[3].style and sets[5].style:
            s3, s1 = sets[3], sets[1]
            # a variable yz cannot be checked for flips, which would drag xz along with xy
            if self.flipflag and s3.style == VARIABLE:
                raise MdgpuError("Fix deform cannot use yz variable with xy")
            if self.flipflag and s3.style == WIGGLE:
                lo, hi = s3.tilt_min, s3.tilt_max
            else:
                lo = hi = s3.tilt_stop
            bad = False
            if self.flipflag:
                ly = s1.hi_start - s1.lo_start
                bad = lo / ly < -0.5 or hi / ly > 0.5
                if s1.style:
                    ly = s1.hi_stop - s1.lo_stop
                    bad = bad or lo / ly < -0.5 or hi / ly > 0.5
            if bad:
                raise MdgpuError("Fix deform is changing yz too much with xy")
        h_rate = np.zeros(6)
        h_ratelo = np.zeros(3)
        for i in range(3):
            s = sets[i]
            if s.style in (FINAL, DELTA, SCALE, VEL, ERATE):
                if delt != 0.0:
                    dlo_dt = (s.lo_stop - s.lo_start) / delt
                    dhi_dt = (s.hi_stop - s.hi_start) / delt
                else:
                    dlo_dt = dhi_dt = 0.0
                h_rate[i] = dhi_dt - dlo_dt
                h_ratelo[i] = dlo_dt
        for i in range(3, 6):
            s = sets[i]
            if s.style in (FINAL, DELTA, VEL, ERATE):
                h_rate[i] = (s.tilt_stop - s.tilt_start) / delt if delt != 0.0 else 0.0
        if self.remap == "v" and not getattr(sim.backend, "remaps_velocity", True):
            raise NotSupportedError(f"fix deform remap v is not supported on the {sim.backend.name} backend yet")
        box.h_rate, box.h_ratelo = h_rate, h_ratelo
        # LAMMPS's domain->deform_vremap / deform_groupbit (read by the wrap)
        box.vremap_bit = self.bit if self.remap == "v" else 0

    # --- the step: LAMMPS's FixDeform::end_of_step ---------------------------------------------
    def end_of_step(self, sim):
        box = sim.state.box
        sets = self.set
        h_rate, h_ratelo = box.h_rate, box.h_ratelo
        delta = float(sim.step - sim.begin_step)
        if delta != 0.0:
            delta /= sim.end_step - sim.begin_step
        delt = (sim.step - sim.begin_step) * sim.dt
        h = box.h
        if any(s.style == VARIABLE for s in sets):
            for comp in sim.computes.values():
                comp.clear()
        for i in range(3):
            s = sets[i]
            v = s.values
            if s.style == NONE:
                s.lo_target, s.hi_target = float(box.lo[i]), float(box.hi[i])
            elif s.style == TRATE:
                mid = 0.5 * (s.lo_start + s.hi_start)
                s.lo_target = mid - 0.5 * ((s.hi_start - s.lo_start) * math.exp(v[0] * delt))
                s.hi_target = mid + 0.5 * ((s.hi_start - s.lo_start) * math.exp(v[0] * delt))
                h_rate[i] = v[0] * h[i]
                h_ratelo[i] = -0.5 * h_rate[i]
            elif s.style == WIGGLE:
                s.lo_target = s.lo_start - 0.5 * v[0] * math.sin(TWOPI * delt / v[1])
                s.hi_target = s.hi_start + 0.5 * v[0] * math.sin(TWOPI * delt / v[1])
                h_rate[i] = TWOPI / v[1] * v[0] * math.cos(TWOPI * delt / v[1])
                h_ratelo[i] = -0.5 * h_rate[i]
            elif s.style == VARIABLE:
                d = sim.variables.equal(s.hvar)
                s.lo_target = s.lo_start - 0.5 * d
                s.hi_target = s.hi_start + 0.5 * d
                h_rate[i] = sim.variables.equal(s.hratevar)
                h_ratelo[i] = -0.5 * h_rate[i]
            elif s.style != VOLUME:
                s.lo_target = s.lo_start + delta * (s.lo_stop - s.lo_start)
                s.hi_target = s.hi_start + delta * (s.hi_stop - s.hi_start)
        for i in range(3):
            s = sets[i]
            if s.style != VOLUME:
                continue
            mid = 0.5 * (s.lo_start + s.hi_start)
            d1 = sets[s.dynamic1]
            if s.substyle == ONE_FROM_ONE:
                fx = sets[s.fixed]
                half = 0.5 * (s.vol_start / (d1.hi_target - d1.lo_target) / (fx.hi_start - fx.lo_start))
            elif s.substyle == ONE_FROM_TWO:
                d2 = sets[s.dynamic2]
                half = 0.5 * (s.vol_start / (d1.hi_target - d1.lo_target) / (d2.hi_target - d2.lo_target))
            else:
                fx = sets[s.fixed]
                half = 0.5 * math.sqrt(s.vol_start / (d1.hi_target - d1.lo_target) / (fx.hi_start - fx.lo_start) *
                                       (s.hi_start - s.lo_start))
            s.lo_target, s.hi_target = mid - half, mid + half
        if box.triclinic:
            for i in range(3, 6):
                s = sets[i]
                v = s.values
                if s.style == NONE:
                    s.tilt_target = float(_tilt(box, i))
                elif s.style == TRATE:
                    s.tilt_target = s.tilt_start * math.exp(v[0] * delt)
                    h_rate[i] = v[0] * h[i]
                elif s.style == WIGGLE:
                    s.tilt_target = s.tilt_start + v[0] * math.sin(TWOPI * delt / v[1])
                    h_rate[i] = TWOPI / v[1] * v[0] * math.cos(TWOPI * delt / v[1])
                elif s.style == VARIABLE:
                    s.tilt_target = s.tilt_start + sim.variables.equal(s.hvar)
                    h_rate[i] = sim.variables.equal(s.hratevar)
                else:
                    s.tilt_target = s.tilt_start + delta * (s.tilt_stop - s.tilt_start)
                # the target's image nearest the current tilt (LAMMPS's own arithmetic, so the
                # tilt rounds as there)
                idenom = 1 if i == 3 else 0
                denom = sets[idenom].hi_target - sets[idenom].lo_target
                current = h[i] / h[idenom]
                while s.tilt_target / denom - current > 0.0:
                    s.tilt_target -= denom
                while s.tilt_target / denom - current < 0.0:
                    s.tilt_target += denom
                if abs(s.tilt_target / denom - 1.0 - current) < abs(s.tilt_target / denom - current):
                    s.tilt_target -= denom
            if self.flipflag:
                self._plan_flip(sim)
        lo = np.array(box.lo, dtype=np.float64)
        hi = np.array(box.hi, dtype=np.float64)
        for i in range(3):
            if sets[i].style:
                lo[i], hi[i] = sets[i].lo_target, sets[i].hi_target
        tilt = [box.yz, box.xz, box.xy]
        if box.triclinic:
            for i in range(3, 6):
                if sets[i].style:
                    tilt[i - 3] = sets[i].tilt_target
        bit = self.bit if self.remap == "x" else 0
        owner = _box_owner(sim, self)
        if owner is not None:
            # a barostat on the dimensions left (fix npt/nph on a tilted box) holds its own copy
            # of the box: the change goes through it, or its next remap would undo it
            owner.take_box(sim, bit, lo, hi, np.array(tilt, dtype=np.float64), [s.style != NONE for s in sets])
            return
        sim.backend.box_set(sim.state, bit, lo, hi, np.array(tilt, dtype=np.float64))


    # --- the box flip: LAMMPS's FixDeform flip in end_of_step, done in pre_exchange ----------------
    def _plan_flip(self, sim):
        """A tilt target past half its box length: the flipped tilts (yz first, which moves
        xz by xy; then xz and xy by one x length; none in a non-periodic x or y) and a forced
        reneighbouring at the next step, whose pre_exchange flips the box."""
        sets = self.set
        xprd = sets[0].hi_target - sets[0].lo_target
        yprd = sets[1].hi_target - sets[1].lo_target
        xprdinv, yprdinv = 1.0 / xprd, 1.0 / yprd
        t3, t4, t5 = sets[3].tilt_target, sets[4].tilt_target, sets[5].tilt_target
        if not (t3 * yprdinv < -0.5 or t3 * yprdinv > 0.5 or t4 * xprdinv < -0.5 or t4 * xprdinv > 0.5
                or t5 * xprdinv < -0.5 or t5 * xprdinv > 0.5):
            return
        per = sim.state.box.periodic
        fxy = fxz = fyz = 0
        if per[1]:
            if t3 * yprdinv < -0.5:
                t3 += yprd
                t4 += t5
                fyz = 1
            elif t3 * yprdinv > 0.5:
                t3 -= yprd
                t4 -= t5
                fyz = -1
        if per[0]:
            if t4 * xprdinv < -0.5:
                t4 += xprd
                fxz = 1
            if t4 * xprdinv > 0.5:
                t4 -= xprd
                fxz = -1
            if t5 * xprdinv < -0.5:
                t5 += xprd
                fxy = 1
            if t5 * xprdinv > 0.5:
                t5 -= xprd
                fxy = -1
        # LAMMPS keeps the last flip's values when this one flips nothing
        self._tilt_flip = (t3, t4, t5)
        if fxy or fxz or fyz:
            if not has_box_flip(sim.backend):
                raise NotSupportedError(f"fix deform flip is not supported on the {sim.backend.name} backend yet; "
                                        "use flip no")
            self._flips = (fxy, fxz, fyz)
            self.flip = True
            self.next_reneighbor = sim.step + 1

    def pre_exchange(self, sim):
        """LAMMPS's FixDeform::pre_exchange: the flip planned at the last end_of_step."""
        if not self.flip:
            return
        t3, t4, t5 = self._tilt_flip
        self.set[3].tilt_target, self.set[4].tilt_target, self.set[5].tilt_target = t3, t4, t5
        sim.backend.box_flip(sim.state, self._flips, (t3, t4, t5))
        owner = _box_owner(sim, self)
        if owner is not None:
            owner.take_tilt(sim, (t3, t4, t5))
        self.flip = False


def _box_owner(sim, me):
    """The fix whose own copy of the box must take this fix's changes (take_box), or None."""
    for f in sim.fixes:
        if f is not me and hasattr(f, "takes_box") and f.takes_box(sim):
            return f
    return None


def _volume(box):
    L = box.lengths
    return float(L[0] * L[1] * L[2])


def _link_volumes(sets):
    """LAMMPS's links of a volume dimension to the others (fixed, dynamic1, dynamic2)."""
    for i in range(3):
        s = sets[i]
        if s.style != VOLUME:
            continue
        o1, o2 = (i + 1) % 3, (i + 2) % 3
        st1, st2 = sets[o1].style, sets[o2].style
        if st1 == NONE:
            if st2 in (NONE, VOLUME):
                raise MdgpuError("Fix deform volume setting is invalid")
            s.substyle, s.fixed, s.dynamic1 = ONE_FROM_ONE, o1, o2
        elif st2 == NONE:
            if st1 in (NONE, VOLUME):
                raise MdgpuError("Fix deform volume setting is invalid")
            s.substyle, s.fixed, s.dynamic1 = ONE_FROM_ONE, o2, o1
        elif st1 == VOLUME:
            if st2 in (NONE, VOLUME):
                raise MdgpuError("Fix deform volume setting is invalid")
            s.substyle, s.fixed, s.dynamic1 = TWO_FROM_ONE, o1, o2
        elif st2 == VOLUME:
            if st1 in (NONE, VOLUME):
                raise MdgpuError("Fix deform volume setting is invalid")
            s.substyle, s.fixed, s.dynamic1 = TWO_FROM_ONE, o2, o1
        else:
            s.substyle, s.dynamic1, s.dynamic2 = ONE_FROM_TWO, o1, o2
