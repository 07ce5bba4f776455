"""The minimiser loop every min style shares (LAMMPS's Min): set-up, the energy/force function,
stopping criteria, force norms, thermo rows and the statistics printed after a minimisation.

The search vectors (x0, g, h of the line searches, xhold of the rebuild check) and the
algebra of every style go through ``backend.min_vectors(sim)`` (``self.vec``): host float64
arrays in storage order on the host backends, device arrays on cuda, where an evaluation
moves only a few scalars to the host (energies, dot products, norms, the rebuild flag) and
no per-atom array. A neighbour rebuild may wrap atoms into the box and reorder storage: the
vectors follow their atoms (by id on the host, with the build's permutation on the device)
and the line-search origin x0 is shifted by the same periodic image (LAMMPS's reset_coords).
The extra global degrees of freedom of fixes such as box/relax stay host scalars.

Neighbour lists are rebuilt as LAMMPS does during a minimisation, whatever ``neigh_modify``
says: decided at every evaluation (every 1 delay 0) when an atom moved more than half the
skin since the last build.
"""
from __future__ import annotations

import dataclasses
import time

import numpy as np

from .. import domain
from ..backends import box_change
from ..backends.host_min_vectors import ATOM_SQMAX, DOT, SQMAX
from ..compute.base import Demand
from ..errors import MdgpuError

# LAMMPS's stop conditions, in its order (Min::stopstrings).
(MAXITER, MAXEVAL, ETOL, FTOL, DOWNHILL, ZEROALPHA, ZEROFORCE, ZEROQUAD, TRSMALL, INTERROR,
 TIMEOUT, MAXVDOTF) = range(12)
STOP_STRINGS = ("max iterations", "max force evaluations", "energy tolerance", "force tolerance",
                "search direction is not downhill", "linesearch alpha is zero", "forces are zero",
                "quadratic factors are zero", "trust region too small", "HFTN minimizer error",
                "walltime limit reached", "max iterations with v.f negative")

# Smallest normalisation of the relative energy change (LAMMPS's EPS_ENERGY).
EPS_ENERGY = 1.0e-8

_STYLES: dict[str, type] = {}


def min_style(name):
    """Register a Minimizer subclass under its LAMMPS min_style name."""
    def register(cls):
        cls.style = name
        _STYLES[name] = cls
        return cls
    return register


class Minimizer:
    """One minimisation of ``sim`` with ``settings`` (MinSettings). After :meth:`run`:
    ``stop`` (index into STOP_STRINGS), ``einitial``, ``eprevious``, ``efinal`` (energy, per atom
    when thermo normalises), ``fnorm2_init/final``, ``fnorminf_init/final`` (force units),
    ``alpha_final``, ``niter``, ``neval``, ``builds``, ``dangerous``, ``loop_time`` (s)."""

    style = "base"
    #: True for the line-search styles: only they take the extra global degrees of freedom
    #: of fixes such as box/relax (LAMMPS's searchflag)
    searchflag = False

    def __init__(self, sim, settings):
        self.sim = sim
        self.settings = settings
        self.niter = self.neval = 0
        self.alpha_final = 0.0
        self.ecurrent = self.eprevious = self.einitial = self.efinal = 0.0
        self.fnorm2_init = self.fnorm2_final = self.fnorminf_init = self.fnorminf_final = 0.0
        self.builds = self.dangerous = 0
        self.stop = MAXITER
        self.loop_time = self.cpu_time = 0.0
        self.result = None
        # fixes with extra global degrees of freedom (min_dof: fix box/relax) and their forces
        self.extra_fixes = []
        self.nextra = 0
        self.fextra = np.zeros(0)
        self.vec = None

    # --- the run ----------------------------------------------------------------------
    def run(self, etol, ftol, maxiter, maxeval):
        sim = self.sim
        if sim.state is None:
            raise MdgpuError("Minimize command before simulation box is defined")
        self.etol, self.ftol, self.maxeval = float(etol), float(ftol), int(maxeval)
        self.firststep = sim.step
        self.laststep = sim.step + int(maxiter)
        saved_neighbor, dt_init = sim.neighbor, sim.dt
        sim.neighbor = dataclasses.replace(sim.neighbor, every=1, delay=0, check=True)
        try:
            self._setup()
            t0, cpu0 = time.perf_counter(), time.process_time()
            self.stop = self.iterate(int(maxiter))
            if self.stop != MAXITER:
                # Early exit: one more evaluation at the final positions (not counted, as
                # LAMMPS's), then the last row and every dump at this iteration.
                self.demand = self._demand_now(True)
                self.ecurrent = self.energy_force(False)
                self._output(force=True)
            self.loop_time = time.perf_counter() - t0
            self.cpu_time = time.process_time() - cpu0
            self.efinal = self.ecurrent
            self.fnorm2_final = float(np.sqrt(self.fnorm_sqr()))
            self.fnorminf_final = float(np.sqrt(self.fnorm_inf()))
        finally:
            sim.neighbor, sim.dt = saved_neighbor, dt_init
            if self.vec is not None:
                self.vec.close()
        self._finish()
        return self

    def _setup(self):
        sim = self.sim
        sim._check_ready()
        st = sim.state
        from ..simulation import RunStats
        sim.stats = RunStats(timers={"Pair": 0.0, "Neigh": 0.0, "Comm": 0.0, "Output": 0.0, "Modify": 0.0})
        sim._run_rows = {}
        sim._run_start = sim.step
        sim._loop_t0 = None
        sim.begin_step, sim.end_step = sim.step, self.laststep
        self.norm = self._thermo_norm()
        domain.check_box_changes(sim.fixes)  # LAMMPS's Domain::init, as at a run's set-up
        self.extra_fixes = [f for f in sim.fixes if hasattr(f, "min_dof")]
        for fix in self.extra_fixes:
            fix.min_init(sim)
        self.nextra = sum(f.min_dof() for f in self.extra_fixes)
        self.fextra = np.zeros(self.nextra)
        if self.nextra:
            st.box.changing = True  # LAMMPS's domain->box_change: binning and checks follow the box
        self.init_style()
        reporter_hook(sim, "min_start", self)
        if self.nextra:
            warn = getattr(sim.reporter, "warning", None)
            if warn is not None:
                warn(sim, f"Energy due to {self.nextra} extra global DOFs will be included in minimizer energies")
        sim.temp_count = st.natoms
        counts = np.bincount(st.types, minlength=st.ntypes + 1) if st.natoms else np.zeros(st.ntypes + 1)
        sim.tables = sim.pair.tables(counts)
        sim.backend.attach(st, sim.tables, sim.neighbor.skin)
        self.vec = sim.backend.min_vectors(sim)
        self.setup_style()
        sim.backend.sync_from_host(st)
        sim._rebuild(setup=True)
        sim.backend.sync_to_host(st)
        self._hold()
        self.ago = 0
        if self.nextra and not self.searchflag:
            raise MdgpuError("Cannot use a damped dynamics min style with fix box/relax")
        sim._check_overlaps()
        for comp in sim.computes.values():
            comp.clear()
            comp.init(sim)
        sim._demanders = [c for c in (*sim.fixes, *sim.dumps) if hasattr(c, "demand_at")]
        # Fixes that act during a minimisation (LAMMPS's min_setup / min_post_force: setforce,
        # addforce, aveforce, enforce2d); the others (integrators, thermostats) are idle.
        self.min_fixes = [f for f in sim.fixes if getattr(f, "in_minimize", False)]
        self.demand = self._demand_now(True)
        self.result = sim._compute_forces(self.demand)
        sim._check_finite(self.result, sim.step)
        for fix in self.min_fixes:
            fix.setup(sim)
        sim.backend.sync_to_host(st)
        sim.stats.force_evals += 1
        sim.stats.energy_evals += 1
        self.ecurrent = self._energy(self.result)
        self.einitial = self.ecurrent
        self.fnorm2_init = float(np.sqrt(self.fnorm_sqr()))
        self.fnorminf_init = float(np.sqrt(self.fnorm_inf()))
        sim._loop_t0 = time.perf_counter()
        sim._last_output = (sim.step, sim._loop_t0)
        sim._print_thermo(self.result, header=True)
        sim._write_dumps()

    def _finish(self):
        sim, st = self.sim, self.sim.state
        sim.backend.sync_to_host(st)
        run_table = {k: np.asarray(v) for k, v in sim._run_rows.items()}
        sim.thermo_runs.append(run_table)
        sim._append_thermo(run_table)
        sim.stats.builds, sim.stats.dangerous = self.builds, self.dangerous
        sim.loop_time = self.loop_time
        reporter_hook(sim, "min_end", self)
        sim.output.flush()

    def _thermo_norm(self):
        ts = self.sim.thermo_settings
        norm = ts.norm if ts.norm is not None else self.sim.units.name == "lj"
        return bool(norm) and self.sim.state.natoms > 0

    # --- per iteration ------------------------------------------------------------------
    def next_iteration(self):
        """Advance the step counter (one step per iteration, as LAMMPS's ntimestep) and say
        what this iteration's evaluations must compute (thermo rows need energy, virial)."""
        sim = self.sim
        sim.step += 1
        self.niter += 1
        self.demand = self._demand_now(sim._thermo_due(sim.step, self.laststep))
        return sim.step

    def _demand_now(self, thermo_due) -> Demand:
        d = self.sim._demand(self.sim.step, thermo_due)
        # box/relax reads the virial pressure at every evaluation
        return Demand(True, d.virial or self.nextra > 0, d.peratom)

    def output(self):
        """The thermo row and dumps of this iteration when they are due."""
        self._output(force=False)

    def _output(self, force):
        sim = self.sim
        t = time.perf_counter()
        be, st = sim.backend, sim.state
        if force or sim._thermo_due(sim.step, self.laststep):
            sim.stats.energy_evals += 1
            if sim.reporter.reads_host_state(sim):
                be.sync_to_host(st)
            else:  # a row of device reductions: the control block and the box only
                getattr(be, "sync_control", be.sync_to_host)(st)
            sim._print_thermo(self.result)
        if force:
            if sim.dumps:
                be.sync_to_host(st)
            for d in sim.dumps:
                d.write(sim.state, sim.step)
        else:
            sim._write_dumps()
        sim.stats.timers["Output"] += time.perf_counter() - t

    def energy_converged(self):
        """LAMMPS's energy tolerance: relative change of the last iteration below etol."""
        ec, ep = self.ecurrent, self.eprevious
        return abs(ec - ep) < self.etol * 0.5 * (abs(ec) + abs(ep) + EPS_ENERGY)

    def force_converged(self, fdotf=None):
        """The force norm (min_modify norm) below ftol; only checked when ftol > 0."""
        if self.ftol <= 0.0:
            return False
        norm = self.settings.norm
        if norm == "max":
            fdotf = self.fnorm_max()
        elif norm == "inf":
            fdotf = self.fnorm_inf()
        elif fdotf is None:
            fdotf = self.fnorm_sqr()
        return fdotf < self.ftol * self.ftol

    # --- energy and forces ----------------------------------------------------------------
    def energy_force(self, resetflag):
        """Potential energy at the current positions (pe: with the fixes' energies that fix_modify
        energy yes lets in; per atom when thermo normalises) and the
        forces in ``state.f``; ``resetflag``: shift the line-search origin x0 with atoms that
        a rebuild wrapped through a periodic face."""
        sim, st, vec = self.sim, self.sim.state, self.vec
        timers = sim.stats.timers
        a = time.perf_counter()
        self.ago += 1
        rebuilt = False
        half = 0.5 * sim.neighbor.skin
        trigger = half * half
        if self.nextra and any(st.box.image_periodic):
            # LAMMPS's check_distance on a changing box: the skin less the corners' moves
            if st.box.triclinic:
                trigger = box_change.trigger_sq_tri(st.box, self.corners_hold, 2.0 * half)
            else:
                trigger = box_change.trigger_sq(st.box, self.lo_hold, self.hi_hold, 2.0 * half)
        if vec.moved(trigger):
            if self.ago == 1:
                self.dangerous += 1
            n_before = st.natoms
            vec.begin_rebuild()
            sim._rebuild()
            if st.natoms != n_before:
                raise MdgpuError("Lost atoms during a minimization are not supported by mdgpu")
            vec.end_rebuild()
            self.builds += 1
            self.ago = 0
            self._hold()
            rebuilt = True
        b = time.perf_counter()
        result = sim._compute_forces(self.demand)
        sim._check_finite(result, sim.step)
        c = time.perf_counter()
        for fix in self.min_fixes:
            fix.post_force(sim)
        vec.after_evaluation()
        d = time.perf_counter()
        timers["Neigh"] += b - a
        timers["Pair"] += c - b
        timers["Modify"] += d - c
        sim.stats.force_evals += 1
        self.result = result
        if rebuilt and resetflag:
            self.reset_coords()
        return self._energy(result)

    def _energy(self, result):
        sim = self.sim
        st = sim.state
        e = result.energy + sim.tables.etail / st.box.volume
        # LAMMPS minimises its pe compute, which holds the energies fix_modify energy yes
        # lets in (fix indent, walls, springs): read after the fixes' post_force of this
        # evaluation, so the line search and etol see the same energy as thermo's pe
        for fix in sim.fixes:
            if getattr(fix, "thermo_energy", False):
                e += float(fix.compute_scalar(sim))
        if self.nextra:
            k = 0
            for fix in self.extra_fixes:
                n = fix.min_dof()
                e += fix.min_energy(self.sim, result, self.fextra[k:k + n])
                k += n
        return e / st.natoms if self.norm else e

    def _hold(self):
        """Positions (and box corners) at a neighbour build, for the next rebuild decision."""
        st = self.sim.state
        self.vec.copy("xhold", "x")
        if self.nextra:
            self.lo_hold = np.array(st.box.lo, dtype=np.float64)
            self.hi_hold = np.array(st.box.hi, dtype=np.float64)
            self.corners_hold = box_change.corners(st.box) if st.box.triclinic else None

    def reset_coords(self):
        """Hook of the line searches (x0 follows atoms wrapped at a rebuild)."""

    # --- norms ----------------------------------------------------------------------------------
    def fnorm_sqr(self):
        s = self.vec.reduce((DOT, "f", "f"))[0]
        for fe in self.fextra:
            s += fe * fe
        return s

    def fnorm_inf(self):
        """Largest squared force component (the extra degrees of freedom included)."""
        s = self.vec.reduce((SQMAX, "f", None))[0]
        for fe in self.fextra:
            s = max(s, fe * fe)
        return s

    def fnorm_max(self):
        """Largest squared per-atom force (each extra degree of freedom counts as one)."""
        s = self.vec.reduce((ATOM_SQMAX, "f", None))[0]
        for fe in self.fextra:
            s = max(s, fe * fe)
        return s

    # --- style hooks ------------------------------------------------------------------------
    def init_style(self):
        """Before set-up (LAMMPS's init of the style)."""

    def setup_style(self):
        """Before the set-up force evaluation (fire and quickmin zero the velocities)."""

    def iterate(self, maxiter) -> int:
        raise NotImplementedError


def reporter_hook(sim, name, mz):
    hook = getattr(sim.reporter, name, None)
    if hook is not None:
        hook(sim, mz)
