"""``fix ID GROUP msst x|y|z shockvel [q Q] [mu MU] [p0 P0] [v0 V0] [e0 E0] [tscale T] [dftb yes|no]
[beta B]``: LAMMPS's Multi-Scale Shock Technique (Reed, Fried, Joannopoulos, PRL 90, 235503
(2003)). The box length along the shock direction d is an extended-system coordinate: the
volume rate omega obeys domega/dt = A - B omega, A = M (P_dd - p0 - P_R) / (Q nktv2p mvv2e),
B = M mu / (Q V), P_R = M u_s^2 (V0 - V) / V0^2 nktv2p mvv2e (M the total mass, u_s the shock
speed; A changes sign where V > V0 and A > 0), solved exactly over half a step at fixed V, atoms
and velocities (Taylor branch at small B dt/2); atom velocities obey dv/dt = f/m + D v with
D = mu omega^2 / (m V sum v.v) (- 2 omega / V along d), each half step solved exactly
(v <- e^{D dt/2} (C + D v - C e^{-D dt/2}) / D, Taylor branch at small D dt/2). The box
is dilated about its centre along d twice per step (V -> V + omega dt/2, positions through
lamda coordinates, v_d of every atom scaled with the box), atoms of the group drift between.

Order as LAMMPS's FixMSST: initial_integrate = pressure, omega half step, a trial velocity
half step only to form the new sum v.v, the velocity half step with it, dilation, drift,
dilation; final_integrate = velocity half step (the sum v.v of the first half), pressure, new
sum v.v, omega half step, Lagrangian position. Pressure: the fix's own ``all temp`` /
``all pressure`` computes (KE tensor of all atoms, pair virial with tail). Set-up (every run):
v0, p0 = P_dd and e0 = pe + ke on the first run unless given; with tscale > 0 a fraction tscale
of the kinetic energy moves into the volume motion (omega = -sqrt(tscale M sum m v^2 / Q),
group velocities scaled by sqrt(1 - tscale)).

Outputs: f_ID = the extended-system energy (ecouple: LAMMPS's ecouple_flag, so fix_modify
energy is refused as LAMMPS refuses it), f_ID[1..4] = dhugoniot (temperature units),
drayleigh (pressure units), Lagrangian speed (velocity), Lagrangian position (distance).

Host backends only (reference, cpu): the per-atom exponential velocity update has no device
primitive, so the cuda backend refuses the fix. float64 throughout. The dftb keyword needs
DFTB+ through fix external, which mdgpu does not have (beta only acts with it: parsed and
checked, unused). Not modelled: LAMMPS's restart of omega / p0 / v0 / e0 through a restart file.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .. import parse
from ..errors import MdgpuError, NotSupportedError
from ..compute.base import Demand
from ..compute.pe import step_result
from ..styles import fix_style
from .base import Fix, group_dof

ILLEGAL = "Illegal fix msst command"
# Backend.box_dilate's block: factors (3), fixed point (3), new lo (3), new hi (3)
BOXF, FIXED, SIZE = 0, 3, 12
SMALL = 1.0e-06  # LAMMPS's switch to the Taylor branches


@njit(cache=True)
def _vsum(v, sel):
    """sum v.v over the group, one atom after the other (LAMMPS's compute_vsum)."""
    t = 0.0
    for i in range(v.shape[0]):
        if sel[i]:
            t += v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1] + v[i, 2] * v[i, 2]
    return t


@njit(cache=True)
def _mvv_diag(v, mass, types):
    """sum m v_d v_d per dimension over all atoms (compute temp's KE tensor diagonal, before mvv2e)."""
    t0 = t1 = t2 = 0.0
    for i in range(v.shape[0]):
        m = mass[types[i]]
        t0 += m * v[i, 0] * v[i, 0]
        t1 += m * v[i, 1] * v[i, 1]
        t2 += m * v[i, 2] * v[i, 2]
    return t0, t1, t2


@njit(cache=True)
def _velocity_half(v, f, mass, types, sel, ftm2v, mu, omega, vsum, vol, sd, dthalf):
    """dv/dt = C + D v over dt/2 per component, C = f/m, D as the module docstring says."""
    for i in range(v.shape[0]):
        if not sel[i]:
            continue
        m = mass[types[i]]
        for k in range(3):
            c = f[i, k] * ftm2v / m
            d = mu * omega * omega / (vsum * m * vol)
            if k == sd:
                d -= 2.0 * omega / vol
            if abs(dthalf * d) > SMALL:
                expd = math.exp(d * dthalf)
                v[i, k] = expd * (c + d * v[i, k] - c / expd) / d
            else:
                v[i, k] = v[i, k] + (c + d * v[i, k]) * dthalf + 0.5 * (d * d * v[i, k] + c * d) * dthalf * dthalf


@fix_style("msst")
class FixMSST(Fix):
    time_integrate = True
    box_change = True
    # TotEng + ecouple is not constant in LAMMPS either: in tests/test_msst.py's z-viscous run it
    # rises by about tscale KE over the first 10 steps (-1.453 -> -1.247 eV), then drifts ~1e-2
    conserves_energy = False
    scalar_flag = True
    vector_flag = True
    size_vector = 4
    extscalar = True
    extvector = False

    def __init__(self, fix_id, group, bit, opts):
        super().__init__(fix_id, group, bit)
        self.o = opts
        self.direction = opts["direction"]
        self.velocity = opts["velocity"]
        self.qmass, self.mu, self.tscale = opts["q"], opts["mu"], opts["tscale"]
        self.p0, self.v0, self.e0 = opts["p0"], opts["v0"], opts["e0"]
        self.p0_set, self.v0_set, self.e0_set = opts["p0_set"], opts["v0_set"], opts["e0_set"]
        self.omega = 0.0
        self.lagrangian_position = 0.0
        self.velocity_sum = 0.0
        self._sim = None

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        if len(args) < 1 or args[0] not in ("x", "y", "z"):
            raise MdgpuError(ILLEGAL)
        # LAMMPS reads the shock speed even when it is missing (its numeric refusal)
        o = {"direction": "xyz".index(args[0]), "velocity": parse.number(args[1] if len(args) > 1 else None), "q": 10.0, "mu": 0.0,
             "p0": 0.0, "v0": 1.0, "e0": 0.0, "p0_set": False, "v0_set": False, "e0_set": False,
             "tscale": 0.01, "beta": 0.0}
        if o["velocity"] < 0.0:
            raise MdgpuError(ILLEGAL)
        k = 2
        while k < len(args):
            key = args[k]
            if key not in ("q", "mu", "p0", "v0", "e0", "tscale", "dftb", "beta"):
                raise MdgpuError(ILLEGAL)
            if k + 2 > len(args):
                raise MdgpuError(ILLEGAL)
            word = args[k + 1]
            if key == "dftb":
                if parse.logical(word):
                    raise NotSupportedError("fix msst dftb yes (DFTB+ through fix external) is not supported by mdgpu")
            else:
                o[key] = parse.number(word)
                if key in ("p0", "v0", "e0"):
                    o[key + "_set"] = True
                elif key == "tscale" and not 0.0 <= o[key] <= 1.0:
                    raise MdgpuError("Fix msst tscale must satisfy 0 <= tscale < 1")
                elif key == "beta" and not 0.0 <= o[key] <= 1.0:
                    raise MdgpuError(ILLEGAL)
            k += 2
        return cls(fix_id, group, bit, o)

    def at_definition(self, sim, spacing=None):
        if not all(sim.state.box.periodic):
            raise MdgpuError("Fix msst requires a periodic box")

    def modify_temp(self, sim, cid):
        raise NotSupportedError("fix_modify temp of fix msst is not supported by mdgpu")

    def modify_press(self, sim, cid):
        raise NotSupportedError("fix_modify press of fix msst is not supported by mdgpu")

    def demand_at(self, sim, step):
        # the pressure every half step, pe for e0 and dhugoniot
        return Demand(energy=True, virial=True)

    # --- the fix's temperature / pressure / pe computes ------------------------------------
    def _volume(self, st):
        lo, hi = st.box.lo, st.box.hi
        return float(hi[0] - lo[0]) * float(hi[1] - lo[1]) * float(hi[2] - lo[2])

    def _pressure(self, sim):
        """P_dd of the fix's ``all pressure`` compute: (KE_dd + W_dd + ptail / V) / V nktv2p."""
        st, u = sim.state, sim.units
        res = step_result(sim)
        if res is None or res.virial is None:
            raise MdgpuError("Virial was not tallied on needed timestep")
        sd = self.direction
        ke = _mvv_diag(st.v, st.mass, st.types)[sd] * u.mvv2e
        inv_volume = 1.0 / self._volume(st)
        w = float(res.virial[sd]) + float(sim.tables.ptail) * inv_volume
        return (ke + w) * inv_volume * u.nktv2p

    def _etotal(self, sim):
        """pe (pair + tail) + ke of all atoms (LAMMPS's compute_etotal), energy units."""
        st, u = sim.state, sim.units
        res = step_result(sim)
        if res is None or res.energy is None:
            raise MdgpuError("Energy was not tallied on needed timestep")
        epot = float(res.energy) + float(sim.tables.etail) / self._volume(st)
        t = _mvv_diag(st.v, st.mass, st.types)
        # compute temp's scalar times dof kB / 2, i.e. sum m v^2 mvv2e / 2
        temp = (t[0] + t[1] + t[2]) * self.tfactor
        return epot + temp * 0.5 * self.dof * u.boltz

    # --- run --------------------------------------------------------------------------------
    def setup(self, sim):
        st, be = sim.state, sim.backend
        if not be.scalars([0.0]).on_host:
            raise NotSupportedError(f"fix msst is not supported on the {be.name} backend yet "
                                    "(its per-atom velocity update has no device primitive)")
        if st.box.triclinic:
            raise NotSupportedError("fix msst with a triclinic box is not supported by mdgpu")
        if st.box.dimension != 3:
            raise NotSupportedError("fix msst in a 2d simulation is not supported by mdgpu")
        self.at_definition(sim)
        self._sim = sim
        u = sim.units
        _, self.dof, self.tfactor = group_dof(sim, 1)  # the fix's temperature compute is group all
        self.total_mass = float(st.per_atom_mass().sum())
        self.dthalf = 0.5 * sim.dt
        self.sc = be.scalars(np.zeros(SIZE))
        self.lagrangian_position = 0.0
        sel = st.in_group(self.bit)
        p_current = self._pressure(sim)
        self.velocity_sum = _vsum(st.v, sel)
        if not self.v0_set:
            self.v0, self.v0_set = self._volume(st), True
        if not self.p0_set:
            self.p0, self.p0_set = p_current, True
        if not self.e0_set:
            self.e0, self.e0_set = self._etotal(sim), True
        t = _mvv_diag(st.v, st.mass, st.types)
        ke_temp = (t[0] + t[1] + t[2]) * u.mvv2e
        if ke_temp > 0.0 and self.tscale > 0.0:
            # some kinetic energy into the volume motion: compression starts at once
            fac1 = self.tscale * self.total_mass / self.qmass * ke_temp / u.mvv2e
            self.omega = -math.sqrt(fac1)
            st.v[sel] *= math.sqrt(1.0 - self.tscale)

    def _omega_half(self, sim, p_current, vol):
        u = sim.units
        p_msst = u.nktv2p * u.mvv2e * self.velocity * self.velocity * self.total_mass * (self.v0 - vol) / (self.v0 * self.v0)
        a = self.total_mass * (p_current - self.p0 - p_msst) / (self.qmass * u.nktv2p * u.mvv2e)
        b = self.total_mass * self.mu / (self.qmass * vol)
        if vol > self.v0 and a > 0.0:
            a = -a  # keeps the volume from blowing up (LAMMPS's guard)
        h, w = self.dthalf, self.omega
        if b * h > SMALL:
            self.omega = (w + a * (math.exp(b * h) - 1.0) / b) * math.exp(-b * h)
        else:
            self.omega = w + (a - b * w) * h + 0.5 * (b * b * w - a * b) * h * h

    def _velocity_half(self, sim, sel, vol):
        st = sim.state
        _velocity_half(st.v, st.f, st.mass, st.types, sel, sim.units.ftm2v, self.mu, self.omega,
                       self.velocity_sum, vol, self.direction, self.dthalf)

    def _dilate(self, sim, factor):
        """The box along d scaled by ``factor`` about its centre, every atom through lamda,
        v_d of every atom scaled with it (LAMMPS's FixMSST::remap)."""
        st, be, s = sim.state, sim.backend, self.sc.data
        sd = self.direction
        s[BOXF:BOXF + 3] = 1.0
        s[BOXF + sd] = factor
        s[FIXED + sd] = 0.5 * (float(st.box.lo[sd]) + float(st.box.hi[sd]))
        dims = tuple(d == sd for d in range(3))
        be.box_dilate(st, 1, self.sc, BOXF, dims)
        st.v[:, sd] *= factor

    def initial_integrate(self, sim):
        st = sim.state
        sel = st.in_group(self.bit)
        p_current = self._pressure(sim)
        vol = self._volume(st)
        self._omega_half(sim, p_current, vol)
        # the sum v.v half a step ahead, from a trial half step that is then undone
        self.velocity_sum = _vsum(st.v, sel)
        old = st.v.copy()
        self._velocity_half(sim, sel, vol)
        self.velocity_sum = _vsum(st.v, sel)
        st.v[sel] = old[sel]
        self._velocity_half(sim, sel, vol)
        vol1 = vol + self.omega * self.dthalf
        self._dilate(sim, vol1 / vol)
        st.x[sel] += sim.dt * st.v[sel]
        vol2 = vol1 + self.omega * self.dthalf
        self._dilate(sim, vol2 / vol1)

    def final_integrate(self, sim):
        st = sim.state
        sel = st.in_group(self.bit)
        self._velocity_half(sim, sel, self._volume(st))
        p_current = self._pressure(sim)
        self.velocity_sum = _vsum(st.v, sel)
        vol = self._volume(st)
        self._omega_half(sim, p_current, vol)
        self.lagrangian_position -= self.velocity * vol / self.v0 * sim.dt

    # --- outputs ----------------------------------------------------------------------------
    def compute_scalar(self, sim=None):
        """The extended-system energy (energy units): Q omega^2 / 2M - M u_s^2 (1 - V/V0)^2 / 2
        - p0 (V0 - V)."""
        sim = sim or self._sim
        if sim is None:
            return 0.0
        u = sim.units
        vol = self._volume(sim.state)
        x = 1.0 - vol / self.v0
        energy = self.qmass * self.omega * self.omega / (2.0 * self.total_mass) * u.mvv2e
        energy -= 0.5 * self.total_mass * self.velocity * self.velocity * x * x * u.mvv2e
        energy -= self.p0 * (self.v0 - vol) / u.nktv2p
        return energy

    def ecouple(self):
        return self.compute_scalar()

    def compute_vector(self, i, sim=None):
        """[dhugoniot (temperature), drayleigh (pressure), Lagrangian speed (velocity),
        Lagrangian position (distance)], index from 0."""
        sim = sim or self._sim
        if sim is None:
            return 0.0
        u = sim.units
        vol = self._volume(sim.state)
        if i == 0:
            e = self._etotal(sim)
            p = self._pressure(sim)
            dhugo = (0.5 * (p + self.p0) * (self.v0 - vol)) / u.nktv2p + self.e0 - e
            return dhugo / (self.dof * u.boltz)
        if i == 1:
            p = self._pressure(sim)
            return p - self.p0 - self.total_mass * self.velocity * self.velocity * u.mvv2e \
                * (1.0 - vol / self.v0) * u.nktv2p / self.v0
        if i == 2:
            return self.velocity * (1.0 - vol / self.v0)
        if i == 3:
            return self.lagrangian_position
        return 0.0
