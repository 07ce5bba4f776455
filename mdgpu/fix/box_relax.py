"""``fix ID GROUP box/relax keyword value ...``: LAMMPS's box relaxation during ``minimize``.
Keywords iso|aniso|tri Ptarget, x|y|z|xy|xz|yz Ptarget, couple none|xyz|xy|yz|xz, nreset N,
vmax fraction, dilate all|partial, scalexy|scalexz|scaleyz yes|no, fixedpoint x y z; defaults
as LAMMPS (couple none, vmax 0.0001, dilate all, nreset 0, tilt scaling on where a tilt is
non-zero and its second dimension periodic, fixed point the box centre at the fix command).

The box adds 1 (iso), 3 (aniso) or 6 (tri) global degrees of freedom to the line-search
minimisers (cg, sd): each is a strain s_d = L_d / L_d,0 - 1 of the box at the minimisation's
set-up (tilts: tilt change over the box's x or y length). The minimised energy is
pe + P_target (V - V0) (plus, for a non-hydrostatic target, the strain energy
1/2 Tr(sigma h h^T) of LAMMPS's deviatoric stress sigma), and the force on a strain is
(P - P_target) times the volume it sweeps, in energy units (1 / nktv2p). P is the virial
pressure (no kinetic part, pair tail included) of the last force evaluation, coupled as the
couple keyword says. The minimiser calls the ``min_*`` hooks below (LAMMPS's Fix::min_*);
outside a minimisation the fix does nothing, as LAMMPS's.
"""
from __future__ import annotations

import math

import numpy as np

from .. import parse
from ..errors import MdgpuError
from ..styles import fix_style
from . import _temp_compute as tc
from .base import Fix

NONE, XYZ, XY, YZ, XZ = range(5)
ISO, ANISO, TRICLINIC = range(3)
COUPLES = {"xyz": XYZ, "xy": XY, "yz": YZ, "xz": XZ, "none": NONE}


@fix_style("box/relax")
class FixBoxRelax(Fix):
    box_change = True
    extscalar = True

    def __init__(self, fix_id, group, bit, words):
        super().__init__(fix_id, group, bit)
        self.words = words
        self.eng = 0.0

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        if len(args) < 2:
            raise MdgpuError("Illegal fix box/relax command: missing argument(s)")
        return cls(fix_id, group, bit, list(args))

    # --- the fix command ------------------------------------------------------------------
    def box_params(self):
        """The box parameters (x y z yz xz xy) the fix changes (LAMMPS's box_change); set at
        the fix command."""
        return tuple(bool(f) for f in getattr(self, "p_flag", ()))

    def at_definition(self, sim, spacing=None):
        """LAMMPS's constructor: keywords in order, then its checks (they need the box)."""
        box = sim.state.box
        dim = box.dimension
        per = box.periodic
        self.dimension = dim
        self.pcouple, self.allremap, self.vmax = NONE, True, 0.0001
        self.deviatoric, self.nreset = False, 0
        pt, pf = [0.0] * 6, [0] * 6
        sxy = bool(per[1] and box.xy != 0.0)
        syz = sxz = False
        if per[2] and dim == 3:
            syz, sxz = box.yz != 0.0, box.xz != 0.0
        fixed = [0.5 * (float(box.lo[d]) + float(box.hi[d])) for d in range(3)]
        a, k = self.words, 0
        while k < len(a):
            key = a[k]

            def need(n):
                if k + n > len(a):
                    raise MdgpuError(f"Illegal fix box/relax {key} command: missing argument(s)")
            if key in ("iso", "aniso", "tri"):
                need(2)
                p = parse.number(a[k + 1])
                self.pcouple = XYZ if key == "iso" else NONE
                pt[0] = pt[1] = pt[2] = p
                pf[0] = pf[1] = pf[2] = 1
                if key == "tri":
                    sxy = sxz = syz = False
                    pt[3] = pt[4] = pt[5] = 0.0
                    pf[3] = pf[4] = pf[5] = 1
                if dim == 2:
                    pt[2], pf[2] = 0.0, 0
                    if key == "tri":
                        pt[3] = pt[4] = 0.0
                        pf[3] = pf[4] = 0
                k += 2
            elif key in ("x", "y", "z", "yz", "xz", "xy"):
                need(2)
                i = ("x", "y", "z", "yz", "xz", "xy").index(key)
                pt[i], pf[i] = parse.number(a[k + 1]), 1
                self.deviatoric = True
                if key == "yz":
                    syz = False
                elif key == "xz":
                    sxz = False
                elif key == "xy":
                    sxy = False
                k += 2
                if dim == 2 and key in ("z", "yz", "xz"):
                    raise MdgpuError(f"Fix box/relax {key} not allowed for a 2d simulation")
            elif key == "couple":
                need(2)
                if a[k + 1] not in COUPLES:
                    raise MdgpuError(f"Illegal fix box/relax couple command: {a[k + 1]} unknown")
                self.pcouple = COUPLES[a[k + 1]]
                k += 2
            elif key == "dilate":
                need(2)
                if a[k + 1] not in ("all", "partial"):
                    raise MdgpuError(f"Illegal fix box/relax dilate command: {a[k + 1]} unkown")
                self.allremap = a[k + 1] == "all"
                k += 2
            elif key == "vmax":
                need(2)
                self.vmax = parse.number(a[k + 1])
                if self.vmax <= 0.0:
                    raise MdgpuError(f"Fix box/relax vmax value {fmt(self.vmax)} must be > 0")
                k += 2
            elif key == "nreset":
                need(2)
                self.nreset = parse.integer(a[k + 1])
                if self.nreset < 0:
                    raise MdgpuError(f"Fix box/relax nreset value {self.nreset} must be >= 0")
                k += 2
            elif key in ("scalexy", "scalexz", "scaleyz"):
                need(2)
                v = logical(a[k + 1])
                if key == "scalexy":
                    sxy = v
                elif key == "scalexz":
                    sxz = v
                else:
                    syz = v
                k += 2
            elif key == "fixedpoint":
                need(4)
                fixed = [parse.number(w) for w in a[k + 1:k + 4]]
                k += 4
            else:
                raise MdgpuError(f"Unknown fix box/relax keyword {key}")
        self.p_target, self.p_flag, self.fixedpoint = pt, pf, fixed
        self.scalexy, self.scalexz, self.scaleyz = sxy, sxz, syz
        self._check(box)
        self.pstyle = TRICLINIC if (pf[3] or pf[4] or pf[5]) else \
            ISO if (self.pcouple == XYZ or (dim == 2 and self.pcouple == XY)) else ANISO

    def _check(self, box):
        pf, pt, pc, dim, per = self.p_flag, self.p_target, self.pcouple, self.dimension, box.periodic
        if dim == 2 and (pf[2] or pf[3] or pf[4]):
            raise MdgpuError("Invalid fix box/relax command for a 2d simulation")
        if dim == 2 and pc in (YZ, XZ):
            raise MdgpuError("Invalid fix box/relax command for a 2d simulation")
        if (pc == XYZ and (not pf[0] or not pf[1])) or (pc == XYZ and dim == 3 and not pf[2]) \
                or (pc == XY and (not pf[0] or not pf[1])) or (pc == YZ and (not pf[1] or not pf[2])) \
                or (pc == XZ and (not pf[0] or not pf[2])):
            raise MdgpuError("Invalid fix box/relax command pressure settings")
        for d, name in enumerate("xyz"):
            if pf[d] and not per[d]:
                raise MdgpuError(f"Cannot use fix box/relax with non-periodic {name} dimension")
        if pf[3] and not per[2]:
            raise MdgpuError("Cannot use fix box/relax yz with non-periodic z dimension")
        if pf[4] and not per[2]:
            raise MdgpuError("Cannot use fix box/relax xz with non-periodic z dimension")
        if pf[5] and not per[1]:
            raise MdgpuError("Cannot use fix box/relax xz with non-periodic y dimension")  # LAMMPS's words
        for flag, name, d in ((self.scaleyz, "yz", 2), (self.scalexz, "xz", 2), (self.scalexy, "xy", 1)):
            if flag and not per[d]:
                raise MdgpuError(f"Cannot use fix box/relax with {name} tilt factor scaling with "
                                 f"non-periodic {'xyz'[d]} dimension")
        if pf[3] and self.scaleyz:
            raise MdgpuError("Cannot use fix box/relax with both yz relaxation and scaling on yz tilt factor")
        if pf[4] and self.scalexz:
            raise MdgpuError("Cannot use fix box/relax with both xy relaxation and scaling on xz tilt factor")
        if pf[5] and self.scalexy:
            raise MdgpuError("Cannot use fix box/relax with both xy relaxation and scaling on xy tilt factor")
        if not box.triclinic and (pf[3] or pf[4] or pf[5]):
            raise MdgpuError("Cannot specify Pxy/Pxz/Pyz in fix box/relax with non-triclinic box")
        if pc == XYZ and dim == 3 and (pt[0] != pt[1] or pt[0] != pt[2]):
            raise MdgpuError("Fix box/relax pressure for x, y, and z must be the same with couple xyz")
        if pc == XYZ and dim == 2 and pt[0] != pt[1]:
            raise MdgpuError("Fix box/relax pressure for x and y must be the same with couple xyz")
        for c, i, j, names in ((XY, 0, 1, "x and y"), (YZ, 1, 2, "y and z"), (XZ, 0, 2, "x and z")):
            if pc == c and pt[i] != pt[j]:
                raise MdgpuError(f"Fix box/relax pressure for {names} must be the same with couple "
                                 f"{names[0]}{names[-1]}")

    def modify_temp(self, sim, cid):
        """fix_modify ID temp CID, checked as LAMMPS's; the pressure this fix reads is the
        virial only, so the temperature compute does not enter it."""
        tc.modify_temp(self, sim, cid, f"Could not find fix_modify {self.id} temperature compute ID {{id}}",
                       f"Fix_modify {self.id} temperature compute {{id}} does not compute temperature",
                       f"Temperature compute {cid} for fix modify {self.id} is not for group all",
                       lambda c: c.group != "all")

    # --- minimiser hooks (LAMMPS's Fix::min_*) ---------------------------------------------
    def min_dof(self):
        """Extra global degrees of freedom this fix adds to the minimisation."""
        return {ISO: 1, ANISO: 3, TRICLINIC: 6}[self.pstyle]

    def min_init(self, sim):
        """LAMMPS's init at the minimize command: the reference box and the targets."""
        if not hasattr(self, "pstyle"):  # made outside a script: the fix command's checks now
            self.at_definition(sim)
        box = sim.state.box
        self.nktv2p = sim.units.nktv2p
        self.pv2e = 1.0 / sim.units.nktv2p
        L = box.lengths
        self.xprdinit, self.yprdinit = float(L[0]), float(L[1])
        self.zprdinit = float(L[2]) if self.dimension == 3 else 1.0
        self.vol0 = self.xprdinit * self.yprdinit * self.zprdinit
        self.h0 = [float(v) for v in box.h]
        pf, pt = self.p_flag, self.p_target
        n = pf[0] + pf[1] + pf[2]
        ph = 0.0
        for i in range(3):
            if pf[i]:
                ph += pt[i]
        self.p_hydro = ph / n if n else ph
        for i in range(3):
            if pf[i] and abs(self.p_hydro - pt[i]) > 1.0e-6:
                self.deviatoric = True
        if self.pstyle == TRICLINIC:
            for i in range(3, 6):
                if pf[i] and abs(pt[i]) > 1.0e-6:
                    self.deviatoric = True
        if self.deviatoric:
            self._compute_sigma(box)
        self.box0 = self._box_values(box)
        self.begin_step = sim.step

    @staticmethod
    def _box_values(box):
        return (np.array(box.lo, dtype=np.float64), np.array(box.hi, dtype=np.float64),
                (float(box.yz), float(box.xz), float(box.xy)))

    def _pressure(self, sim, result):
        """(scalar, tensor xx yy zz xy xz yz) of LAMMPS's ``compute pressure ... virial``."""
        if result is None or result.virial is None:
            raise MdgpuError("Virial was not tallied on needed timestep")
        box = sim.state.box
        L = box.lengths
        dim = self.dimension
        volume = float(L[0]) * float(L[1]) if dim == 2 else float(L[0]) * float(L[1]) * float(L[2])
        inv_volume = 1.0 / volume
        w = np.array(result.virial, dtype=np.float64)
        ptail = float(getattr(sim.tables, "ptail", 0.0) or 0.0)
        if ptail:
            for i in range(dim):
                w[i] += ptail * inv_volume
        if dim == 3:
            scalar = (w[0] + w[1] + w[2]) / 3.0 * inv_volume * self.nktv2p
        else:
            scalar = (w[0] + w[1]) / 2.0 * inv_volume * self.nktv2p
        tensor = np.zeros(6)
        for i in (range(6) if dim == 3 else (0, 1, 3)):
            tensor[i] = w[i] * inv_volume * self.nktv2p
        return scalar, tensor

    def _couple(self, sim, result):
        scalar, t = self._pressure(sim, result)
        pc = self.pcouple
        if self.pstyle == ISO:
            p = [scalar] * 3
        elif pc == XYZ:
            ave = 1.0 / 3.0 * (t[0] + t[1] + t[2])
            p = [ave] * 3
        elif pc == XY:
            ave = 0.5 * (t[0] + t[1])
            p = [ave, ave, t[2]]
        elif pc == YZ:
            ave = 0.5 * (t[1] + t[2])
            p = [t[0], ave, ave]
        elif pc == XZ:
            ave = 0.5 * (t[0] + t[2])
            p = [ave, t[1], ave]
        else:
            p = [t[0], t[1], t[2]]
        if self.pstyle == TRICLINIC:  # Voigt order yz xz xy
            p += [t[5], t[4], t[3]]
        if not all(math.isfinite(v) for v in p):
            raise MdgpuError("Non-numeric pressure - simulation unstable")
        return p

    def min_energy(self, sim, result, fextra):
        """The box's energy term (energy units) at the current box; fills ``fextra`` with the
        forces on the box's degrees of freedom (energy units)."""
        pc = self._couple(sim, result)
        box = sim.state.box
        L = box.lengths
        pv2e, vol0, pf = self.pv2e, self.vol0, self.p_flag
        if self.pstyle == ISO:
            scale = float(L[0]) / self.xprdinit
            pt = self.p_target[0]
            if self.dimension == 3:
                eng = pv2e * pt * (scale * scale * scale - 1.0) * vol0
                fextra[0] = pv2e * (pc[0] - pt) * 3.0 * scale * scale * vol0
            else:
                eng = pv2e * pt * (scale * scale - 1.0) * vol0
                fextra[0] = pv2e * (pc[0] - pt) * 2.0 * scale * vol0
        else:
            fextra[:] = 0.0
            sx = float(L[0]) / self.xprdinit if pf[0] else 1.0
            sy = float(L[1]) / self.yprdinit if pf[1] else 1.0
            sz = float(L[2]) / self.zprdinit if pf[2] else 1.0
            ph = self.p_hydro
            eng = pv2e * ph * (sx * sy * sz - 1.0) * vol0
            if pf[0]:
                fextra[0] = pv2e * (pc[0] - ph) * sy * sz * vol0
            if pf[1]:
                fextra[1] = pv2e * (pc[1] - ph) * sx * sz * vol0
            if pf[2]:
                fextra[2] = pv2e * (pc[2] - ph) * sx * sy * vol0
            xi, yi, zi = self.xprdinit, self.yprdinit, self.zprdinit
            if self.pstyle == TRICLINIC:
                if pf[3]:
                    fextra[3] = pv2e * pc[3] * sy * yi * sx * xi * yi
                if pf[4]:
                    fextra[4] = pv2e * pc[4] * sx * xi * sy * yi * xi
                if pf[5]:
                    fextra[5] = pv2e * pc[5] * sx * xi * sz * zi * xi
            if self.deviatoric:
                fdev = self._deviatoric(box)
                if pf[0]:
                    fextra[0] -= fdev[0] * xi
                if pf[1]:
                    fextra[1] -= fdev[1] * yi
                if pf[2]:
                    fextra[2] -= fdev[2] * zi
                if self.pstyle == TRICLINIC:
                    if pf[3]:
                        fextra[3] -= fdev[3] * yi
                    if pf[4]:
                        fextra[4] -= fdev[4] * xi
                    if pf[5]:
                        fextra[5] -= fdev[5] * xi
                eng += self._strain_energy(box)
        self.eng = eng
        return eng

    def min_store(self, sim):
        """The box at the start of a line search (the origin of min_step)."""
        self.box0 = self._box_values(sim.state.box)

    def max_alpha(self, hextra):
        """Largest line-search step: no strain changes by more than vmax."""
        vmax, pf = self.vmax, self.p_flag
        if self.pstyle == ISO:
            return vmax / abs(hextra[0]) if hextra[0] != 0.0 else math.inf
        alpha = 1.0
        for i in range(6 if self.pstyle == TRICLINIC else 3):
            if pf[i]:
                alpha = min(alpha, vmax / abs(hextra[i]) if hextra[i] != 0.0 else math.inf)
        return alpha

    def min_step(self, sim, alpha, hextra, move_atoms=True):
        """Box = line-search origin strained by alpha hextra; the atoms (all, or the group
        with dilate partial) keep their fractional coordinates (Backend.box_set)."""
        pf = self.p_flag
        ds = [0.0] * 6
        if self.pstyle == ISO:
            ds[0] = ds[1] = ds[2] = alpha * hextra[0]
        else:
            for i in range(6 if self.pstyle == TRICLINIC else 3):
                if pf[i]:
                    ds[i] = alpha * hextra[i]
        box = sim.state.box
        h, h0 = box.h, self.h0
        lo0, hi0, tilt0 = self.box0
        lo, hi = lo0.copy(), hi0.copy()
        for i in range(3):
            if pf[i]:
                fp = self.fixedpoint[i]
                lo[i] = lo0[i] + (lo0[i] - fp) / h[i] * ds[i] * h0[i]
                hi[i] = hi0[i] + (hi0[i] - fp) / h[i] * ds[i] * h0[i]
                if lo[i] >= hi[i]:
                    raise MdgpuError("Fix box/relax generated negative box length")
        yz, xz, xy = float(box.yz), float(box.xz), float(box.xy)
        if self.scaleyz:
            yz = (hi[2] - lo[2]) * h0[3] / h0[2]
        if self.scalexz:
            xz = (hi[2] - lo[2]) * h0[4] / h0[2]
        if self.scalexy:
            xy = (hi[1] - lo[1]) * h0[5] / h0[1]
        if self.pstyle == TRICLINIC:
            if pf[3]:
                yz = tilt0[0] + ds[3] * self.yprdinit
            if pf[4]:
                xz = tilt0[1] + ds[4] * self.xprdinit
            if pf[5]:
                xy = tilt0[2] + ds[5] * self.xprdinit
        bit = (1 if self.allremap else self.bit) if move_atoms else 0
        sim.backend.box_set(sim.state, bit, lo, hi, (yz, xz, xy))

    def min_reset_ref(self, sim):
        """nreset: a new reference box (and deviatoric stress) every nreset iterations."""
        if self.deviatoric and self.nreset > 0 and (sim.step - sim.begin_step) % self.nreset == 0:
            self._compute_sigma(sim.state.box)
            return True
        return False

    def compute_scalar(self, sim=None):
        """f_ID: the box's energy term at the last evaluation (0 at step 0, as LAMMPS)."""
        if sim is not None and sim.step == 0:
            return 0.0
        return float(self.eng)

    # --- the deviatoric target ----------------------------------------------------------------
    def _compute_sigma(self, box):
        L = box.lengths
        self.xprdinit, self.yprdinit = float(L[0]), float(L[1])
        self.zprdinit = float(L[2]) if self.dimension == 3 else 1.0
        self.vol0 = self.xprdinit * self.yprdinit * self.zprdinit
        hi0 = [float(v) for v in box.h_inv]
        h0 = self.h0
        hinv = np.array([[hi0[0], hi0[5], hi0[4]], [0.0, hi0[1], hi0[3]], [0.0, 0.0, hi0[2]]])
        pf, pt, ph = self.p_flag, self.p_target, self.p_hydro
        pd = np.zeros((3, 3))
        for i in range(3):
            if pf[i]:
                pd[i, i] = pt[i] - ph
        pd[1, 2] = pd[2, 1] = pt[3]
        pd[0, 2] = pd[2, 0] = pt[4]
        pd[0, 1] = pd[1, 0] = pt[5]
        # the stationarity relation of LAMMPS's deviatoric target with off-diagonal terms
        pd[1, 1] -= pd[1, 2] * hi0[3] * h0[1]
        pd[0, 1] -= pd[0, 2] * hi0[3] * h0[1]
        pd[1, 0] = pd[0, 1]
        pd[0, 0] -= pd[0, 1] * hi0[5] * h0[0] + pd[0, 2] * hi0[4] * h0[0]
        tmp = mat3(hinv, pd)
        sig = mat3(tmp, hinv.T) * self.vol0
        self.sigma = [sig[0, 0], sig[1, 1], sig[2, 2], sig[1, 2], sig[0, 2], sig[0, 1]]

    def _strain_energy(self, box):
        h, s = [float(v) for v in box.h], self.sigma
        if self.dimension == 3:
            d0 = s[0] * (h[0] * h[0] + h[5] * h[5] + h[4] * h[4]) + s[5] * (h[1] * h[5] + h[3] * h[4]) \
                + s[4] * (h[2] * h[4])
            d1 = s[5] * (h[5] * h[1] + h[4] * h[3]) + s[1] * (h[1] * h[1] + h[3] * h[3]) + s[3] * (h[2] * h[3])
            d2 = s[4] * (h[4] * h[2]) + s[3] * (h[3] * h[2]) + s[2] * (h[2] * h[2])
        else:
            d0 = s[0] * (h[0] * h[0] + h[5] * h[5]) + s[5] * h[1] * h[5]
            d1 = s[5] * h[5] * h[1] + s[1] * h[1] * h[1]
            d2 = 0.0
        return 0.5 * (d0 + d1 + d2) * self.pv2e

    def _deviatoric(self, box):
        h, s, p = [float(v) for v in box.h], self.sigma, self.pv2e
        if self.dimension == 3:
            return [p * (h[0] * s[0] + h[5] * s[5] + h[4] * s[4]), p * (h[1] * s[1] + h[3] * s[3]),
                    p * (h[2] * s[2]), p * (h[1] * s[3] + h[3] * s[2]),
                    p * (h[0] * s[4] + h[5] * s[3] + h[4] * s[2]), p * (h[0] * s[5] + h[5] * s[1] + h[4] * s[3])]
        return [p * (h[0] * s[0] + h[5] * s[5]), p * (h[1] * s[1]), 0.0, 0.0, 0.0,
                p * (h[0] * s[5] + h[5] * s[1])]


def mat3(a, b):
    """3 x 3 product summed in LAMMPS's MathExtra order (k = 0, 1, 2)."""
    out = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            out[i, j] = a[i, 0] * b[0, j] + a[i, 1] * b[1, j] + a[i, 2] * b[2, j]
    return out


def fmt(v):
    """A double as LAMMPS's fmt "{}" writes it (shortest form, no trailing .0)."""
    r = repr(float(v))
    return r[:-2] if r.endswith(".0") else r


def logical(word):
    """LAMMPS's utils::logical: yes/no, on/off, true/false, 1/0."""
    w = str(word).lower()
    if w in ("yes", "on", "true", "1"):
        return True
    if w in ("no", "off", "false", "0"):
        return False
    raise MdgpuError(f"Expected boolean parameter instead of '{word}' in input script or data file")
