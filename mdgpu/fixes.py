"""Fixes: operations applied every step at fixed points of the run loop (LAMMPS's order).

Hooks, each optional: ``setup`` (after the set-up force), ``initial_integrate``,
``post_force``, ``final_integrate``, ``end_of_step`` (every ``nevery`` steps). ``ecouple``
is the energy a thermostat has exchanged with the system (lj energy units). Thermostat
targets ramp linearly from Tstart to Tstop over the run (or its start/stop), as LAMMPS.
Host numpy operations on the state, except the velocity-Verlet half steps, which the
backend does.
"""
from __future__ import annotations

import math

import numpy as np

from .errors import MdgpuError


class Fix:
    style = "base"
    time_integrate = False
    nevery = 1
    # Whether econserve (TotEng + ecouple) stays constant up to integration error with this
    # fix: true where the fix tallies the energy it exchanges, false for random kicks and
    # momentum removal, whose exchange LAMMPS does not tally either (no fix langevin tally).
    conserves_energy = True

    def __init__(self, fix_id: str, group: str = "all", bit: int = 1):
        self.id, self.group, self.bit = fix_id, group, bit

    def members(self, state) -> np.ndarray:
        return state.in_group(self.bit)

    @staticmethod
    def host(sim):
        """The state with host arrays current (device backends copy back first)."""
        sim.backend.sync_to_host(sim.state)
        return sim.state

    @staticmethod
    def push(sim):
        """Send host-side changes to the device (no-op on host backends)."""
        sim.backend.sync_from_host(sim.state)

    def ecouple(self) -> float:
        return 0.0


def group_temperature(state, sel):
    """(T, dof) of the atoms in ``sel`` with LAMMPS's compute temp (dof = 3 n - 3)."""
    n = int(sel.sum())
    dof = 3 * n - 3
    if dof <= 0:
        return 0.0, dof
    m = state.per_atom_mass()[sel]
    v = state.v[sel]
    # Not np.dot: a threaded BLAS call here fights the numba thread pool for the cores.
    mv2 = float((m * (v * v).sum(axis=1)).sum())
    return mv2 * (1.0 / dof), dof


def ramp_target(sim, t_start, t_stop):
    """Target at the current step, linear over [beginstep, endstep] of the run."""
    delta = float(sim.step - sim.begin_step)
    if delta != 0.0:
        delta /= sim.end_step - sim.begin_step
    return t_start + delta * (t_stop - t_start)


class FixNVE(Fix):
    """Velocity Verlet for the atoms of the group."""

    style = "nve"
    time_integrate = True

    def initial_integrate(self, sim):
        sim.backend.initial_integrate(sim.state, sim.dt, 0.5 * sim.dt * sim.units.ftm2v, self.bit)

    def final_integrate(self, sim):
        sim.backend.final_integrate(sim.state, 0.5 * sim.dt * sim.units.ftm2v, self.bit)


class FixNVT(Fix):
    """Nose-Hoover chain thermostat with velocity Verlet (LAMMPS ``fix nvt``: chain of 3,
    one loop, no drag by default). The chain is advanced a half step before the first and
    after the second Verlet half step, each time scaling the group's velocities."""

    style = "nvt"
    time_integrate = True

    def __init__(self, fix_id, group, bit, t_start, t_stop, t_period, tchain=3, tloop=1, drag=0.0):
        super().__init__(fix_id, group, bit)
        if t_start <= 0.0 or t_stop <= 0.0:
            raise MdgpuError("target temperatures must be positive")
        if t_period <= 0.0:
            raise MdgpuError("Tdamp must be positive")
        if tchain < 1 or tloop < 1:
            raise MdgpuError("tchain and tloop must be at least 1")
        self.t_start, self.t_stop, self.t_period = t_start, t_stop, t_period
        self.t_freq = 1.0 / t_period
        self.mtchain, self.nc_tchain, self.drag = tchain, tloop, drag
        self.eta = np.zeros(tchain)
        self.eta_dot = np.zeros(tchain + 1)  # the extra element stays 0
        self.eta_dotdot = np.zeros(tchain)
        self.eta_mass = np.zeros(tchain)
        self.t_target = t_start
        self.ke_target = 0.0

    def _compute_temp_target(self, sim):
        self.t_target = ramp_target(sim, self.t_start, self.t_stop)
        self.ke_target = self.tdof * self.t_target

    def setup(self, sim):
        dt = sim.dt
        self.dthalf, self.dt4, self.dt8 = 0.5 * dt, 0.25 * dt, 0.125 * dt
        self.tdrag_factor = 1.0 - (dt * self.t_freq * self.drag / self.nc_tchain)
        self.t_current, self.tdof = group_temperature(self.host(sim), self.members(sim.state))
        if self.tdof <= 0:
            raise MdgpuError(f"fix {self.id} nvt: group {self.group} has no degrees of freedom")
        self._compute_temp_target(sim)
        f2 = self.t_freq * self.t_freq
        self.eta_mass[0] = self.tdof * self.t_target / f2
        for k in range(1, self.mtchain):
            self.eta_mass[k] = self.t_target / f2
        for k in range(1, self.mtchain):
            self.eta_dotdot[k] = (self.eta_mass[k - 1] * self.eta_dot[k - 1] * self.eta_dot[k - 1]
                                  - self.t_target) / self.eta_mass[k]

    def _chain_half_step(self, sim):
        eta, eta_dot, eta_dotdot, eta_mass = self.eta, self.eta_dot, self.eta_dotdot, self.eta_mass
        m = self.mtchain
        f2 = self.t_freq * self.t_freq
        # Masses follow the (possibly ramped) target so the chain keeps its frequency.
        eta_mass[0] = self.tdof * self.t_target / f2
        for k in range(1, m):
            eta_mass[k] = self.t_target / f2
        kecurrent = self.tdof * self.t_current
        eta_dotdot[0] = (kecurrent - self.ke_target) / eta_mass[0] if eta_mass[0] > 0.0 else 0.0
        ncfac = 1.0 / self.nc_tchain
        sel = None
        for _ in range(self.nc_tchain):
            for k in range(m - 1, 0, -1):
                expfac = math.exp(-ncfac * self.dt8 * eta_dot[k + 1])
                eta_dot[k] *= expfac
                eta_dot[k] += eta_dotdot[k] * ncfac * self.dt4
                eta_dot[k] *= self.tdrag_factor
                eta_dot[k] *= expfac
            expfac = math.exp(-ncfac * self.dt8 * eta_dot[1])
            eta_dot[0] *= expfac
            eta_dot[0] += eta_dotdot[0] * ncfac * self.dt4
            eta_dot[0] *= self.tdrag_factor
            eta_dot[0] *= expfac
            factor_eta = math.exp(-ncfac * self.dthalf * eta_dot[0])
            if sel is None:
                sel = self.members(self.host(sim))
            if sel.all():
                sim.state.v *= factor_eta
            else:
                sim.state.v[sel] *= factor_eta
            self.push(sim)
            self.t_current *= factor_eta * factor_eta
            kecurrent = self.tdof * self.t_current
            eta_dotdot[0] = (kecurrent - self.ke_target) / eta_mass[0] if eta_mass[0] > 0.0 else 0.0
            for k in range(m):
                eta[k] += ncfac * self.dthalf * eta_dot[k]
            eta_dot[0] *= expfac
            eta_dot[0] += eta_dotdot[0] * ncfac * self.dt4
            eta_dot[0] *= expfac
            for k in range(1, m):
                expfac = math.exp(-ncfac * self.dt8 * eta_dot[k + 1])
                eta_dot[k] *= expfac
                eta_dotdot[k] = (eta_mass[k - 1] * eta_dot[k - 1] * eta_dot[k - 1] - self.t_target) / eta_mass[k]
                eta_dot[k] += eta_dotdot[k] * ncfac * self.dt4
                eta_dot[k] *= expfac

    def initial_integrate(self, sim):
        self._compute_temp_target(sim)
        self._chain_half_step(sim)
        sim.backend.initial_integrate(sim.state, sim.dt, 0.5 * sim.dt * sim.units.ftm2v, self.bit)

    def final_integrate(self, sim):
        sim.backend.final_integrate(sim.state, 0.5 * sim.dt * sim.units.ftm2v, self.bit)
        self.t_current, self.tdof = group_temperature(self.host(sim), self.members(sim.state))
        self._chain_half_step(sim)

    def ecouple(self):
        kt = self.t_target
        e = self.ke_target * self.eta[0] + 0.5 * self.eta_mass[0] * self.eta_dot[0] * self.eta_dot[0]
        for k in range(1, self.mtchain):
            e += kt * self.eta[k] + 0.5 * self.eta_mass[k] * self.eta_dot[k] * self.eta_dot[k]
        return e


class FixLangevin(Fix):
    """Langevin thermostat: drag -m v / damp plus a uniform random force of matching
    variance, added after the pair forces. The random numbers come from LAMMPS's RanMars
    with the same seed, drawn over the atoms in LAMMPS's storage order (see
    Simulation.lammps_order), so both engines give the same atom the same kick."""

    style = "langevin"
    conserves_energy = False

    def __init__(self, fix_id, group, bit, t_start, t_stop, damp, seed, zero=False):
        super().__init__(fix_id, group, bit)
        from .lammps.random_mars import RanMars
        if t_start < 0.0 or t_stop < 0.0:
            raise MdgpuError("target temperatures must not be negative")
        if damp <= 0.0:
            raise MdgpuError("damp must be positive")
        self.t_start, self.t_stop, self.t_period = t_start, t_stop, damp
        self.random = RanMars(seed)
        self.zero = zero

    def setup(self, sim):
        self.post_force(sim)

    def post_force(self, sim):
        st = self.host(sim)
        t_target = ramp_target(sim, self.t_start, self.t_stop)
        tsqrt = math.sqrt(t_target)
        mass = st.mass
        gfactor1 = np.zeros_like(mass)
        gfactor2 = np.zeros_like(mass)
        for t in range(1, len(mass)):
            if mass[t] > 0.0:
                gfactor1[t] = -mass[t] / self.t_period
                gfactor2[t] = math.sqrt(mass[t]) * math.sqrt(24.0 / self.t_period / sim.dt)
        order = sim.lammps_order()
        order = order[self.members(st)[order]]
        types = st.types[order]
        gamma1 = gfactor1[types]
        gamma2 = gfactor2[types] * tsqrt
        fran = gamma2[:, None] * (self.random.uniform(3 * len(order)).reshape(-1, 3) - 0.5)
        fdrag = gamma1[:, None] * st.v[order]
        st.f[order] += fdrag + fran
        if self.zero and len(order):
            st.f[order] -= fran.sum(axis=0) / len(order)
        self.push(sim)


class FixTempRescale(Fix):
    """Every N steps, if |T - target| > window, move T a fraction of the way to the target."""

    style = "temp/rescale"

    def __init__(self, fix_id, group, bit, nevery, t_start, t_stop, window, fraction):
        super().__init__(fix_id, group, bit)
        if nevery <= 0:
            raise MdgpuError("N must be a positive integer")
        self.nevery, self.t_start, self.t_stop = nevery, t_start, t_stop
        self.window, self.fraction = window, fraction
        self.energy = 0.0

    def end_of_step(self, sim):
        st = self.host(sim)
        sel = self.members(st)
        t_current, dof = group_temperature(st, sel)
        if dof < 1:
            return
        if t_current == 0.0:
            raise MdgpuError(f"fix {self.id} temp/rescale: cannot rescale a temperature of 0")
        t_target = ramp_target(sim, self.t_start, self.t_stop)
        if abs(t_current - t_target) > self.window:
            t_target = t_current - self.fraction * (t_current - t_target)
            factor = math.sqrt(t_target / t_current)
            self.energy += (t_current - t_target) * 0.5 * dof
            st.v[sel] *= factor
            self.push(sim)

    def ecouple(self):
        return self.energy


class FixMomentum(Fix):
    """Every N steps remove the group's centre-of-mass motion (chosen components) and/or its
    angular momentum; ``rescale`` restores the kinetic energy afterwards."""

    style = "momentum"
    conserves_energy = False

    def __init__(self, fix_id, group, bit, nevery, linear=None, angular=False, rescale=False):
        super().__init__(fix_id, group, bit)
        if nevery <= 0:
            raise MdgpuError("N must be a positive integer")
        self.nevery, self.linear, self.angular, self.rescale = nevery, linear, angular, rescale

    def end_of_step(self, sim):
        from .lammps.velocity import zero_momentum, zero_rotation
        st = self.host(sim)
        sel = self.members(st)
        m = st.per_atom_mass()[sel]
        ke_before = float((m * (st.v[sel] ** 2).sum(axis=1)).sum()) if self.rescale else 0.0
        if self.linear is not None:
            zero_momentum(st, sel, dims=self.linear)
        if self.angular:
            zero_rotation(st, sel)
        if self.rescale:
            ke_after = float((m * (st.v[sel] ** 2).sum(axis=1)).sum())
            if ke_after > 0.0:
                st.v[sel] *= math.sqrt(ke_before / ke_after)
        self.push(sim)
