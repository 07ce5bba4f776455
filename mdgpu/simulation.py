"""The run loop: a :class:`Simulation` owns the state, one backend, fixes and writers.

Order of one step (LAMMPS's Verlet):
  1. fixes' initial_integrate (nve: v += dt/2 f/m; x += dt v; nvt: chain half step first),
     then their post_integrate (wall/reflect)
  2. neighbour decision (every/delay/check, or a fix's forced step); on a build: the fixes'
     pre_exchange (box flips), wrap into the box, sort atoms spatially when 1000 steps have
     passed, rebuild lists
  3. pair forces; energy and virial only when this step is printed by thermo
  4. fixes' post_force (langevin), final_integrate (nve, nvt), end_of_step every N steps
     (temp/rescale, momentum)
  5. output: thermo row, dumps (state copied from the backend only on these steps)
Set-up before the first step wraps atoms, builds lists, computes forces, runs the fixes'
``setup`` (langevin adds its first random forces there) and prints the first row.
"""
from __future__ import annotations

import gc
import threading
import time
from dataclasses import dataclass, field

import numpy as np

from . import domain, memory, signals
from .compile_clock import CompileClock
from .compute.base import NOTHING, Demand
from .errors import MdgpuError, PhysicsError
from .fix.nve import FixNVE  # noqa: F401  (re-exported: Simulation users build runs from Python)
from .groups import Groups
from .reporting import OrderTracker, Reporter
from .state import State
from .textout import Output
from .timeout import Timeout
from .units import LJ


@dataclass
class NeighborSettings:
    """``neighbor SKIN bin`` and ``neigh_modify every N delay N check yes|no``."""

    skin: float = 0.3
    every: int = 1
    delay: int = 0
    check: bool = True
    #: type pairs (i, j) with no interaction and no list entry (neigh_modify exclude type)
    exclude: tuple = ()


@dataclass
class ThermoSettings:
    """Output every N steps (0: first and last step of a run) and what the reporter prints.
    ``norm``: extensive quantities per atom; None = the unit style's default (LAMMPS: yes in
    lj units only)."""

    every: int = 0
    keywords: tuple = ("step", "temp", "epair", "emol", "etotal", "press")
    norm: bool | None = None
    # Atoms lost through a fixed face: "error" | "warn" | "ignore" (LAMMPS's thermo_modify lost).
    lost: str = "error"
    # thermo_style name and line layout ("one" | "multi" | "yaml"; thermo_modify line), and
    # thermo_modify format ("line"/"int"/"float"/column index -> C format) and colname
    # (column index -> header): str keys, so restart files keep them as JSON.
    style: str = "one"
    line: str = "one"
    formats: dict = field(default_factory=dict)
    colnames: dict = field(default_factory=dict)


# Front ends that build a Simulation from an input file register here by name (the LAMMPS
# layer registers "lammps" when mdgpu is imported), so the engine never imports them.
FRONTENDS: dict = {}


def _in_notebook() -> bool:
    """True inside a Jupyter kernel (where tqdm.auto draws a widget bar with speed and ETA)."""
    import sys
    if "ipykernel" not in sys.modules:
        return False
    try:
        from IPython import get_ipython
        return getattr(get_ipython(), "kernel", None) is not None
    except Exception:  # IPython absent or not started: a plain interpreter
        return False


class ThermoTable(dict):
    """Thermo columns (LAMMPS header names) as numpy arrays; ``plot`` draws them directly,
    ``to_pandas`` gives a DataFrame when pandas is installed."""

    def plot(self, *columns, x="Step", axes=None):
        from .plotting import thermo_panel
        return thermo_panel(self, list(columns) or None, x=x, axes=axes)

    def to_pandas(self):
        from .errors import optional_import
        return optional_import("pandas", "analysis", "ThermoTable.to_pandas").DataFrame(dict(self))


@dataclass
class RunStats:
    builds: int = 0
    dangerous: int = 0
    energy_evals: int = 0
    force_evals: int = 0
    # evaluations that tallied energy or virial, and per-atom energy/virial (asked by demand)
    tally_evals: int = 0
    peratom_evals: int = 0
    timers: dict = field(default_factory=dict)


class Simulation:
    """State + backend + fixes + thermo/dump writers, advanced by :meth:`run`.

    Quantities are in the unit style ``units`` (an mdgpu.units.Units; default LAMMPS lj).
    """

    def __init__(self, state: State, backend, pair=None, output=None, reporter=None, order_tracker=None,
                 max_memory=None):
        self.state = state
        self.backend = backend
        if max_memory is not None:  # bytes or "8G": runs and big tables refuse beyond it
            backend.max_memory = memory.parse_size(max_memory)
        self.pair = pair
        self.neighbor = NeighborSettings()
        self.thermo_settings = ThermoSettings()
        self.units = LJ  # mdgpu.units.Units of the unit style (LAMMPS's constants)
        self.dimension = 3
        self.step = 0
        # Elapsed time as LAMMPS keeps it (atime at atimestep): a timestep change between runs
        # changes the rate from that step on, not the time already simulated.
        self._atime, self._atimestep = 0.0, 0
        self._dt = self.units.dt
        # Spatial sort of atom storage, as LAMMPS's atom_modify sort default (every 1000 steps).
        self.sort_every = 1000
        self._next_sort = 0
        # Who prints output steps and in which order random streams visit atoms: set by the
        # front end (the LAMMPS layer installs its log format and LAMMPS's storage order).
        self.reporter = reporter or Reporter()
        self.order_tracker = order_tracker or OrderTracker()
        self.fixes: list = []
        self.dumps: list = []
        # {compute ID: Compute} in definition order (mdgpu.compute); invoked by consumers.
        self.computes: dict = {}
        self.groups = Groups()
        self.variables = None  # the script's Variables, for v_ thermo keywords
        self.running = False  # inside run(): set-up and steps
        self._last_result = None
        self._run_start = 0
        self._loop_t0 = None
        self.begin_step = self.end_step = 0
        self.output = output or Output()
        self.thermo = ThermoTable()
        # Progress bar (tqdm): None = when printing to a screen and the run has >= 1000 steps.
        self.progress = None
        self.thermo_runs: list[dict[str, np.ndarray]] = []
        self.last: dict[str, float] = {}
        self.stats = RunStats()
        # (step, atom id, position) of atoms dropped through a non-periodic face, in order.
        self.lost_atoms: list = []
        # Atoms compute temp counts for its dof, fixed when a run is set up (as LAMMPS's
        # dof_compute at init); None before the first run.
        self.temp_count = None
        self._run_lock = threading.Lock()
        # A mdgpu.restart.Resume, set when a restart file was read: the next run's set-up
        # continues the saved run instead of starting afresh.
        self.resume = None
        # LAMMPS's Timer timeout (``timer timeout``, fix halt): checked before each step.
        self.timeout = Timeout()

    @property
    def dt(self) -> float:
        """Timestep (time units)."""
        return self._dt

    @dt.setter
    def dt(self, value: float) -> None:
        self._atime = self.time
        self._atimestep = self.step
        self._dt = float(value)

    @property
    def time(self) -> float:
        """Simulated time at the current step (time units), across timestep changes."""
        return self._atime + (self.step - self._atimestep) * self._dt

    # --- Python API --------------------------------------------------------------------
    @classmethod
    def from_string(cls, text: str, **kwargs):
        """Run LAMMPS input commands given as one string (keywords as :meth:`from_lammps`)."""
        if "lammps_string" not in FRONTENDS:
            raise MdgpuError("the LAMMPS front end is not loaded (import mdgpu)")
        return FRONTENDS["lammps_string"](text, **kwargs)

    def _runner(self):
        runner = getattr(self, "script_runner", None)
        if runner is None:
            if "lammps_runner" not in FRONTENDS:
                raise MdgpuError("the LAMMPS front end is not loaded (import mdgpu)")
            runner = self.script_runner = FRONTENDS["lammps_runner"](self)
        # A clear would replace the Simulation behind the caller's reference: refused there.
        runner.python_driven = True
        return runner

    def command(self, line: str):
        """Execute one LAMMPS command (as the lammps module's ``command``); returns self."""
        if not isinstance(line, str):
            raise MdgpuError(f"command takes a string, got {type(line).__name__}")
        if "\n" in line.strip():
            raise MdgpuError("command takes one line; use commands_string for several")
        return self.commands_string(line)

    def commands_list(self, lines):
        """Execute LAMMPS commands given as a list of strings, in order."""
        if isinstance(lines, str):
            raise MdgpuError("commands_list takes a list of strings; use command or commands_string")
        return self.commands_string("\n".join(lines))

    def commands_string(self, text: str):
        """Execute LAMMPS commands given as one string (lines, ``&`` continuations)."""
        self._runner().run_text(text + "\n", "<command>")
        return self

    def file(self, path: str):
        """Execute the LAMMPS commands of a file, as the lammps module's ``file``."""
        self._runner().run_file(path)
        return self

    def get_thermo(self, keyword: str) -> float:
        """Value of a thermo keyword now (LAMMPS's get_thermo), normalised as thermo prints it."""
        return self._runner().thermo_value(keyword)

    @property
    def natoms(self) -> int:
        return 0 if self.state is None else int(self.state.natoms)

    def extract_global(self, name: str):
        """Global settings by LAMMPS's extract_global names (natoms, nlocal, ntypes, dt,
        ntimestep, boxlo, boxhi, xlo..zhi, units, dimension, atime)."""
        st = self.state
        simple = {"ntimestep": lambda: self.step, "dt": lambda: self.dt, "units": lambda: self.units.name,
                  "dimension": lambda: self.dimension, "atime": lambda: self.time,
                  "natoms": lambda: self.natoms, "nlocal": lambda: self.natoms}
        if name in simple:
            return simple[name]()
        if st is None:
            raise MdgpuError(f"extract_global {name}: the simulation box is not defined yet")
        box = st.box
        boxed = {"ntypes": lambda: int(st.ntypes), "boxlo": lambda: [float(c) for c in box.lo],
                 "boxhi": lambda: [float(c) for c in box.hi]}
        for d, c in enumerate("xyz"):
            boxed[c + "lo"] = lambda d=d: float(box.lo[d])
            boxed[c + "hi"] = lambda d=d: float(box.hi[d])
        if name not in boxed:
            raise MdgpuError(f"extract_global: unknown name {name}")
        return boxed[name]()

    def extract_atom(self, name: str) -> np.ndarray:
        """Per-atom arrays in storage order, as LAMMPS's extract_atom: x v f image (N x 3),
        type id mask (N), mass (per type, index 0 unused). x, v, f and type are the state's
        own arrays: writes go into the state and reach a device backend when the next run sets
        up."""
        st = self.state
        if st is None:
            raise MdgpuError(f"extract_atom {name}: the simulation box is not defined yet")
        self.backend.sync_to_host(st)
        arrays = {"x": "x", "v": "v", "f": "f", "image": "image", "type": "types", "id": "ids",
                  "mask": "mask", "mass": "mass"}
        if name not in arrays:
            raise MdgpuError(f"extract_atom: unknown name {name} (one of {', '.join(arrays)})")
        return getattr(st, arrays[name])

    def save(self, path) -> None:
        """Write a restart file (mdgpu.restart's format, atomically) of the simulation now;
        :meth:`load` and ``run`` continue it bit for bit (cpu and reference backends)."""
        from .restart import save
        save(self, path)

    @classmethod
    def load(cls, path, backend="auto", precision="double", threads=None, output=None, reporter=None):
        """The Simulation a restart file holds, fixes included, ready to continue exactly."""
        from .restart import load
        return load(path, cls, backend=backend, precision=precision, threads=threads, output=output,
                    reporter=reporter)

    @classmethod
    def from_lammps(cls, path, variables=None, backend="auto", precision="double", threads=None,
                    screen=False, log=None, skip_runs=False, progress=None, max_memory=None):
        """Run a LAMMPS input script; returns the Simulation in the state the script left it.

        ``variables``: {name: value or [values]} as ``-var`` on the command line.
        ``skip_runs``: execute set-up commands but take 0 steps in every ``run``.
        ``progress``: tqdm bar during runs (None: when ``screen`` and >= 1000 steps).
        ``max_memory``: bytes or a size such as "8G": refuse runs and tables estimated larger.
        """
        if "lammps" not in FRONTENDS:
            raise MdgpuError("the LAMMPS front end is not loaded (import mdgpu)")
        return FRONTENDS["lammps"](path, variables=variables, backend=backend, precision=precision,
                          threads=threads, screen=screen, log=log, skip_runs=skip_runs, progress=progress,
                          max_memory=max_memory)

    @property
    def positions(self) -> np.ndarray:
        """Positions (N x 3, distance units) in atom id order."""
        self.backend.sync_to_host(self.state)
        return self.state.x[np.argsort(self.state.ids)]

    @property
    def velocities(self) -> np.ndarray:
        self.backend.sync_to_host(self.state)
        return self.state.v[np.argsort(self.state.ids)]

    @property
    def forces(self) -> np.ndarray:
        self.backend.sync_to_host(self.state)
        return self.state.f[np.argsort(self.state.ids)]

    @property
    def box(self):
        return self.state.box

    def keep(self, every: int):
        """Keep a frame in memory every ``every`` steps (for :func:`mdgpu.analysis.universe`)."""
        from .trajectory import FrameRecorder
        self.dumps = [d for d in self.dumps if not isinstance(d, FrameRecorder)]
        self.recorder = FrameRecorder(every, self.dt, clock=lambda: self.time)
        self.dumps.append(self.recorder)
        return self.recorder

    def universe(self, coordinates: str = "unwrapped"):
        """MDAnalysis Universe of the kept frames (lj units; see mdgpu.analysis)."""
        from .analysis import universe
        return universe(self, coordinates)

    # --- checks --------------------------------------------------------------------------
    def _check_ready(self):
        st = self.state
        if self.pair is None:
            raise MdgpuError("no pair style is defined (pair_style lj/cut RC)")
        if st.box.dimension == 2 and getattr(self.pair, "tail", False):
            raise MdgpuError("Cannot use pair tail corrections with 2d simulations")
        present = np.unique(st.types)
        for t in present:
            if not st.mass_set[t]:
                raise MdgpuError(f"mass is not set for atom type {t}")

    def _check_overlaps(self):
        rsq, i, j = self.backend.closest_pair(self.state)
        if i >= 0 and rsq == 0.0:
            a, b = sorted((int(self.state.ids[i]), int(self.state.ids[j])))
            raise PhysicsError(f"atoms {a} and {b} are at the same position "
                             f"({', '.join(f'{c:g}' for c in self.state.x[i])}): the pair force is infinite")

    def _check_finite(self, result, step):
        # Every step, from a probe the force kernels fuse in (ForceResult.finite).
        if not getattr(result, "finite", True):
            raise PhysicsError(f"step {step}: a force or position is not finite; the system blew up "
                             "(timestep too large or atoms too close)")

    # --- output steps -------------------------------------------------------------------
    def _needs(self):
        return self.reporter.needs(self)

    def _demand(self, step, thermo_due) -> Demand:
        """What this step's force evaluation must produce: the reporter's needs on thermo
        steps, OR the ``demand_at(sim, step)`` of every fix and dump that has one (fix
        ave/time on its nevery steps, npt on every step, a dump of pe/atom on its steps)."""
        d = NOTHING
        if thermo_due:
            need = self._needs()
            d = need if isinstance(need, Demand) else Demand(*need)
        for c in self._demanders:
            d = d | c.demand_at(self, step)
        return d

    def _compute_forces(self, demand: Demand):
        st = self.state
        if demand.peratom:
            result = self.backend.compute_forces(st, demand.energy, demand.virial, peratom=True)
        else:
            result = self.backend.compute_forces(st, demand.energy, demand.virial)
        # Per-atom computes (pe/atom, stress/atom) read eatom/vatom of this step from here.
        self.force_result, self.force_step = result, self.step
        self.stats.tally_evals += bool(demand.energy or demand.virial)
        self.stats.peratom_evals += bool(demand.peratom)
        return result

    def _print_thermo(self, result, header=False):
        self.reporter.row(self, result, header)

    # --- the run -----------------------------------------------------------------------
    def _thermo_due(self, step, last_step):
        every = self.thermo_settings.every
        return step == last_step or (every > 0 and step % every == 0)

    @staticmethod
    def _forced_rebuild(step, fixes) -> bool:
        """A fix asked for a build at this step (LAMMPS's next_reneighbor: checked before
        every/delay/check, without counting the step as one since the last build)."""
        return any(getattr(f, "next_reneighbor", -1) == step for f in fixes)

    def _decide_rebuild(self) -> bool:
        nb = self.neighbor
        self._ago += 1
        if self._ago >= nb.delay and self._ago % nb.every == 0:
            if not nb.check:
                return True
            if self.backend.moved_too_far(self.state, 0.5 * nb.skin):
                if self._ago == max(nb.every, nb.delay):
                    self.stats.dangerous += 1
                return True
        return False

    def _update_domain(self, setup=False):
        """Shrink-wrap the box around the atoms and drop atoms outside a non-periodic face, as
        LAMMPS does before its neighbour builds. Backends that keep the box on the device do
        both there (``handles_domain``)."""
        st = self.state
        if all(st.box.periodic):
            return
        be = self.backend
        if be.handles_domain:
            # The device shrink-wraps at its builds; the state comes to the host only when
            # atoms went beyond a fixed face, and goes back without them.
            if setup:
                # Host positions are the device's at set-up: the host box is reset too, for
                # the spatial sort's bins (the device computes the same bounds).
                domain.reset_box(st.box, st.x)
            if not st.box.has_fixed_face or be.count_lost(st) == 0:
                return
            be.sync_to_host(st)
            domain.reset_box(st.box, st.x)
            self.drop_atoms(domain.outside(st.box, st.x))
            be.attach(st, self.tables, self.neighbor.skin)
            return
        # Periodic dimensions are left to the backend's wrap: neither step looks at them.
        domain.reset_box(st.box, st.x)
        lost = domain.outside(st.box, st.x)
        if lost.any():
            self.drop_atoms(lost)

    def drop_atoms(self, lost):
        """Remove the atoms flagged in ``lost`` (storage order), recording them as lost at this step."""
        st = self.state
        idx = np.flatnonzero(lost)
        for i in idx:
            self.lost_atoms.append((self.step, int(st.ids[i]), st.x[i].copy()))
        self.order_tracker.on_lost(self, st.ids[idx])
        st.remove(lost)

    def _rebuild(self, setup=False):
        try:
            self._update_domain(setup)
            # Sorted at every run's set-up and then every sort_every steps at a build, as
            # LAMMPS does; the front end's order tracker follows (see stream_order).
            if self.sort_every > 0 and (setup or self.step >= self._next_sort):
                self.order_tracker.on_sort(self)
                self.backend.sort_atoms(self.state)
                self._next_sort = (self.step // self.sort_every + 1) * self.sort_every
            self.backend.build_neighbors(self.state)
        except MdgpuError as exc:  # a blow-up found at the build: say at which step
            raise MdgpuError(f"step {self.step}: {exc}") from None
        self._ago = 0

    # --- order of per-atom random streams -------------------------------------------------
    def stream_order(self) -> np.ndarray:
        """Storage indices in the order per-atom random streams (fix langevin, velocity loop
        local) visit atoms: the front end's order tracker decides (LAMMPS's storage order
        when a LAMMPS script drives the run)."""
        return self.order_tracker.order(self)

    def setup(self, resume=None):
        """Prepare a run: tables, lists, forces at the current step, fixes' set-up.
        ``resume`` (mdgpu.restart.Resume): continue a restart file's run (no sort, its
        neighbour list and forces, fixes without set-up) so the run goes on bit for bit."""
        self._check_ready()
        st = self.state
        self.temp_count = st.natoms
        counts = np.bincount(st.types, minlength=st.ntypes + 1) if st.natoms else np.zeros(st.ntypes + 1)
        self.pair.exclude = self.neighbor.exclude
        self.tables = self.pair.tables(counts)
        st.box.changing = any(getattr(f, "box_change", False) for f in self.fixes)
        domain.check_box_changes(self.fixes)
        memory.check_run(self)  # refuse a run that cannot fit before the backend allocates
        if resume is None:  # LAMMPS's setup_pre_exchange: before the set-up build (fix balance)
            for fix in self.fixes:
                if hasattr(fix, "setup_pre_exchange"):
                    fix.setup_pre_exchange(self)
        self.backend.attach(st, self.tables, self.neighbor.skin)
        if resume is None:
            self._rebuild(setup=True)
        else:
            resume.rebuild(self)
        if not all(st.box.periodic):
            self.backend.sync_to_host(st)  # the box a device backend shrink-wrapped, for the first row
        self._check_overlaps()
        for comp in self.computes.values():
            comp.clear()  # the state may have changed since a value was cached at this step
            comp.init(self)
        self._demanders = [c for c in (*self.fixes, *self.dumps) if hasattr(c, "demand_at")]
        result = self._last_result = self._compute_forces(self._demand(self.step, True))
        self._check_finite(result, self.step)
        if resume is not None:
            resume.after_forces(self)
        # Fixes set up through the backend's group primitives: no copy to the host first.
        for fix in self.fixes:
            if resume is not None and resume.continue_fix(self, fix):
                continue
            if hasattr(fix, "setup"):
                fix.setup(self)
        return result

    def run(self, nsteps: int, start: int | None = None, stop: int | None = None, post: bool = True,
            every: int | None = None, callback=None):
        """Advance ``nsteps`` steps, printing thermo and writing dumps.

        ``start``/``stop``: the steps over which thermostat targets ramp (LAMMPS's run
        start/stop), default this run's first and last step. ``post``: full timing summary.
        ``callback(sim)`` is called every ``every`` steps (and at the run's first step) with
        the host copy of the state current, on any backend; treat the state as read-only there.
        """
        if isinstance(nsteps, bool) or not isinstance(nsteps, (int, np.integer)):
            raise MdgpuError(f"number of steps must be an integer, got {nsteps!r}")
        nsteps = int(nsteps)
        if nsteps > 2**31 - 1:  # LAMMPS's bound on a run's length (an int)
            raise MdgpuError(f"Invalid run command N value: {nsteps}")
        if callback is not None:
            if not callable(callback):
                raise MdgpuError("callback must be callable: callback(sim)")
            if isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 1:
                raise MdgpuError(f"every must be a positive number of steps with a callback, got {every!r}")
        elif every is not None:
            raise MdgpuError("every is the interval of a callback: give callback= too")
        if not self._run_lock.acquire(blocking=False):
            raise MdgpuError("this Simulation is already running (a run from another thread); "
                             "wait for it to finish")
        try:
            with CompileClock() as clock:
                return self._run(nsteps, start, stop, post, every, callback, clock)
        finally:
            self.running = False
            self._run_lock.release()

    def _run(self, nsteps, start, stop, post, every, callback, clock):
        if nsteps < 0:
            raise MdgpuError(f"number of steps must not be negative, got {nsteps}")
        if self.state is None:
            raise MdgpuError("the simulation box is not defined yet (create_box comes first)")
        for name, value in (("start", start), ("stop", stop)):
            if value is not None and (isinstance(value, bool) or not isinstance(value, (int, np.integer))
                                      or value < 0):
                raise MdgpuError(f"Invalid run command {name} value: {value!r}")
        last_step = self.step + nsteps
        self.begin_step = self.step if start is None else start
        self.end_step = last_step if stop is None else stop
        if self.begin_step > self.step:
            raise MdgpuError(f"run start {self.begin_step} is after the first step of the run ({self.step})")
        if self.end_step < last_step:
            raise MdgpuError(f"run stop {self.end_step} is before the last step of the run ({last_step})")
        if self.timeout.expired():
            return self  # LAMMPS skips every run once the timeout expired (nothing printed)
        if not any(f.time_integrate for f in self.fixes):
            self.reporter.warning(self, "No fixes with time integration, atoms won't move")
        st = self.state
        self.stats = RunStats(timers={"Pair": 0.0, "Neigh": 0.0, "Comm": 0.0, "Output": 0.0, "Modify": 0.0})
        self._run_rows = {}
        self._run_start = self.step
        self._loop_t0 = None
        self.reporter.run_start(self)
        self.running = True  # LAMMPS's whichflag: fixes' values are read only at their times
        resume, self.resume = self.resume, None
        result = self.setup(resume)
        self.timeout.init_run()
        self.stats.force_evals += 1
        self.stats.energy_evals += 1
        self._loop_t0 = time.perf_counter()
        self._last_output = (self.step, self._loop_t0)
        self._print_thermo(result, header=True)
        self._write_dumps()
        if callback is not None:
            callback(self)
        timers = self.stats.timers
        pc = time.perf_counter
        # Compiled run segments (cpu backend): the steps up to the next one where Python must
        # act run in one compiled call; `resumed`: that call did the next step's integrate and
        # decided its rebuild, so the step goes on from the build.
        segments = getattr(self.backend, "segment_runner", None)
        if any(hasattr(f, "pre_exchange") for f in self.fixes):
            segments = None  # a segment builds inside its compiled call, past a fix's pre_exchange
        segments = segments(self, last_step, every, callback) if segments is not None else None
        # Compile (or load from numba's cache) what the steps will call before the clock
        # starts: numba's lock time in the loop is left out anyway, but not the first-call
        # costs around it, nor the collection of the compiler's garbage.
        warm_up = getattr(self.backend, "warm_up", None)
        if warm_up is not None and st.natoms and nsteps:
            warm_up(st, self.dt, 0.5 * self.dt * self.units.ftm2v)
        if segments is not None and nsteps:
            segments.warm_up()
        if clock.count:
            gc.collect()
        cpu0 = time.process_time()
        t0 = self._loop_t0 = pc()
        # numba compiling (or loading from its cache) a kernel first used in the loop is not
        # simulation time: it is taken out of the section it happened in and of Loop time.
        compiled0 = clock.seconds
        post_integrate = [f for f in self.fixes if hasattr(f, "post_integrate")]
        post_force = [f for f in self.fixes if hasattr(f, "post_force")]
        end_of_step = [f for f in self.fixes if hasattr(f, "end_of_step")]
        # LAMMPS's pre_exchange: on a reneighbouring step, before the build (the box flip of
        # fix deform and npt/nph); a fix's next_reneighbor forces that step's build, as
        # Neighbor::decide. Runs with such a fix take the per-step path (no segments above).
        pre_exchange = [f for f in self.fixes if hasattr(f, "pre_exchange")]
        nb = self.neighbor
        device_decides = getattr(self.backend, "decides_rebuild_on_device", False)
        if device_decides:
            builds0, danger0 = self.backend.neighbor_stats()
        bar = self._progress_bar(nsteps)
        tick = max(1, nsteps // 200)
        k = shown = 0
        timeout = self.timeout

        def warn(text):
            self.reporter.warning(self, text)
        while k < nsteps:
            if timeout.check(k, warn):
                nsteps = k  # the run ends here, as LAMMPS's update->nsteps = i
                break
            resumed = False
            if segments is not None:
                a, ca = pc(), clock.seconds
                ran, resumed = segments.advance(min(nsteps - k, timeout.steps_to_check(k)))
                timers["Pair"] += pc() - a - (clock.seconds - ca)
                k += ran
                if k == nsteps:
                    break
                if ran and not resumed and timeout.check(k, warn):
                    nsteps = k
                    break
            if bar is not None and k - shown >= tick:
                bar.update(k - shown)
                shown = k
            k += 1
            self.step += 1
            step = self.step
            a = pc()
            ca = clock.seconds
            if not resumed:
                for fix in self.fixes:
                    fix.initial_integrate(self) if hasattr(fix, "initial_integrate") else None
                for fix in post_integrate:
                    fix.post_integrate(self)
            b = pc()
            cb = clock.seconds
            if device_decides:
                # every/delay/check and the build stay on the device: no read-back per step; a
                # fix's next_reneighbor (known on the host) forces the build after its pre_exchange
                if pre_exchange and self._forced_rebuild(step, pre_exchange):
                    for fix in pre_exchange:
                        fix.pre_exchange(self)
                    self.backend.request_build()
                self.backend.neighbor_step(st, nb.every, nb.delay, nb.check, 0.5 * nb.skin)
            elif resumed or self._forced_rebuild(step, pre_exchange) or self._decide_rebuild():
                for fix in pre_exchange:
                    fix.pre_exchange(self)
                self._rebuild()
                self.stats.builds += 1
            c = pc()
            cc = clock.seconds
            out = self._thermo_due(step, last_step)
            result = self._last_result = self._compute_forces(self._demand(step, out))
            self.stats.force_evals += 1
            self._check_finite(result, step)
            d = pc()
            cd = clock.seconds
            for fix in post_force:
                fix.post_force(self)
            for fix in self.fixes:
                fix.final_integrate(self) if hasattr(fix, "final_integrate") else None
            for fix in end_of_step:
                if step % fix.nevery == 0:
                    fix.end_of_step(self)
            e = pc()
            ce = clock.seconds
            if out:
                self.stats.energy_evals += 1
                if self.reporter.reads_host_state(self):
                    self.backend.sync_to_host(st)
                else:  # a row of device reductions (thermo temp pe press...): no per-atom copy
                    getattr(self.backend, "sync_control", self.backend.sync_to_host)(st)
                self._print_thermo(result)
            self._write_dumps()
            if callback is not None and step % every == 0:
                self.backend.sync_to_host(st)
                callback(self)
            f = pc()
            cf = clock.seconds
            timers["Modify"] += (b - a) - (cb - ca) + (e - d) - (ce - cd)
            timers["Neigh"] += c - b - (cc - cb)
            timers["Pair"] += d - c - (cd - cc)
            timers["Output"] += f - e - (cf - ce)
        loop_compile = clock.seconds - compiled0
        loop_time = pc() - t0 - loop_compile
        if bar is not None:
            bar.close()
        if device_decides:
            builds1, danger1 = self.backend.neighbor_stats()
            self.stats.builds, self.stats.dangerous = builds1 - builds0, danger1 - danger0
        cpu_frac = (time.process_time() - cpu0) / loop_time / max(1, self.backend.nthreads) if loop_time > 0 else 1.0
        self.backend.sync_to_host(st)
        for fix in self.fixes:
            if hasattr(fix, "post_run"):
                fix.post_run(self)
        run_table = {k: np.asarray(v) for k, v in self._run_rows.items()}
        self.thermo_runs.append(run_table)
        self._append_thermo(run_table)
        summary = dict(
            loop_time=loop_time, nsteps=nsteps, natoms=st.natoms, nthreads=self.backend.nthreads,
            dt=self.dt, timers=timers, cpu_fraction=min(cpu_frac, 1.0), nghost=self.backend.ghost_count(),
            nneigh=self.backend.neighbor_count(), builds=self.stats.builds, dangerous=self.stats.dangerous,
            dist_check=self.neighbor.check)
        self.compile_seconds = (compiled0, loop_compile)
        self.reporter.run_end(self, {"summary": summary, "post": post,
                                     "compile": (clock.count, compiled0, loop_compile)})
        self.output.flush()
        self.loop_time = loop_time
        return self

    def _progress_bar(self, nsteps):
        if self.progress is not None:
            show = self.progress
        else:  # by default on long runs printed to a terminal, and in a notebook (tqdm.auto's widget)
            show = nsteps >= 1000 and (self.output.screen is not None or _in_notebook())
        if not show or nsteps == 0:
            return None
        import sys
        from tqdm.auto import tqdm
        return tqdm(total=nsteps, unit="step", desc="run", file=sys.stderr, leave=False, mininterval=0.5,
                    dynamic_ncols=True)

    def _append_thermo(self, table):
        # The row a run starts with repeats the step the previous run ended on: the table keeps
        # one row per step, the later one (it sees what the commands between runs changed).
        if self.thermo and table and "Step" in self.thermo and "Step" in table and len(table["Step"]) \
                and len(self.thermo["Step"]) and self.thermo["Step"][-1] == table["Step"][0]:
            for k in list(self.thermo):
                self.thermo[k] = self.thermo[k][:-1]
        n_old = len(next(iter(self.thermo.values()))) if self.thermo else 0
        n_new = len(next(iter(table.values()))) if table else 0
        # Columns in the order the script names them (dict order), never hash order.
        for k in [*self.thermo, *(k for k in table if k not in self.thermo)]:
            # A column one side lacks is NaN there; an empty side adds nothing (Step stays int).
            parts = [src.get(k, np.full(n, np.nan)) for src, n in ((self.thermo, n_old), (table, n_new)) if n]
            self.thermo[k] = np.concatenate(parts) if parts else np.asarray(table.get(k, []))

    def _write_dumps(self):
        due = [d for d in self.dumps if d.due(self.step)]
        if due:
            self.backend.sync_to_host(self.state)
            # one step's frames of every dump are one record for a signal: a stop names a
            # step that every dump file holds
            with signals.critical():
                for d in due:
                    d.write(self.state, self.step)

    def close(self):
        """Close dump files and the log."""
        for d in self.dumps:
            d.close()
        self.output.close()
