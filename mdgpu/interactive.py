"""Interactive runs: advance in chunks (optionally in a background thread), change the
simulation between chunks with every change logged, and step backward.

Determinism is what makes stepping backward exact. Every chunk is a ``Simulation.run`` of
``chunk`` steps starting on a multiple of ``chunk``, so its set-up (neighbour build, spatial
sort) happens at the same steps whatever path led there; a checkpoint is a full copy of the
state and of every object that evolves (fixes with their thermostat chains and random
generators, pair coefficients, LAMMPS's storage order) taken at chunk boundaries; and
changes are applied only at chunk boundaries. Restoring the nearest checkpoint and running
forward with the same logged changes then reproduces the run bit for bit.

Memory: a checkpoint holds x, v, f (3 x 24 bytes per atom), ids, types, image, mask (~32
bytes per atom), i.e. about 110 bytes per atom: 3.5 MB for 32k atoms, so the default depth
of 64 checkpoints is about 220 MB at 32k atoms (``memory_bytes`` reports it).
"""
from __future__ import annotations

import copy
import math
import threading
import time
from dataclasses import dataclass, field

import numpy as np

from .errors import MdgpuError
from .textout import Output


@dataclass
class Change:
    step: int
    kind: str
    args: tuple


@dataclass
class Branch:
    """A timeline left behind when a change was made after a rewind."""

    log: list
    checkpoints: dict
    end_step: int


@dataclass
class _Checkpoint:
    step: int
    arrays: dict
    objects: dict
    nbytes: int = 0


@dataclass
class Frame:
    """A copy of what a viewer needs, taken between chunks (positions in id order)."""

    step: int
    x: np.ndarray
    types: np.ndarray
    speed: np.ndarray
    box: np.ndarray
    temperature: float
    extra: dict = field(default_factory=dict)


class Interactive:
    """Drive ``sim`` interactively. ``chunk``: steps per chunk (changes and checkpoints happen
    between chunks); ``checkpoint_every``: chunks between checkpoints; ``depth``: checkpoints
    kept (a ring: the oldest is dropped)."""

    def __init__(self, sim, chunk: int = 10, checkpoint_every: int = 10, depth: int = 64):
        if sim.state is None:
            raise MdgpuError("the simulation has no box yet")
        chunk = _count(chunk, "chunk", 1)
        checkpoint_every = _count(checkpoint_every, "checkpoint_every", 1)
        depth = _count(depth, "depth", 1)
        if sim.step % chunk:
            raise MdgpuError(f"start at a multiple of the chunk ({chunk} steps); the simulation is at step {sim.step}")
        self.sim = sim
        self.chunk = chunk
        self.checkpoint_every = checkpoint_every
        self.depth = depth
        self.log: list[Change] = []
        self.branches: list[Branch] = []
        self.checkpoints: dict[int, _Checkpoint] = {}
        self._applied_upto = sim.step
        self._boundary = None
        self._parked = []
        self._lock = threading.RLock()
        self._thread = None
        self._stop = threading.Event()
        # An exception of the background thread, kept for the caller: play(), pause() and
        # wait() raise it (the thread itself stops at once and prints nothing).
        self._error: BaseException | None = None
        self.frame: Frame | None = None
        self.on_frame = None  # callback(frame) after each chunk (viewers)
        self._quiet()
        self._checkpoint()
        self._take_frame()

    # --- running ------------------------------------------------------------------------
    def _quiet(self):
        sim = self.sim
        sim.output = Output()
        sim.progress = False
        sim.thermo_settings.keywords = ("step",)  # nothing to compute: forces only, every step
        sim.thermo_settings.every = 0

    def _forward_to(self, target):
        """Run to step ``target``. Runs are split at chunk boundaries and at logged changes
        only, so any path to a step performs the same runs; a stop inside a chunk is undone
        by restarting that chunk from its first step when the run goes on."""
        sim = self.sim
        if sim.step % self.chunk and self._boundary is not None and self._boundary.step < sim.step:
            self._restore(self._boundary)
        while sim.step < target:
            b = sim.step
            if b % self.chunk == 0:
                self._boundary = self._snapshot()
            if b > self._applied_upto:
                for ch in self.log:
                    if ch.step == b:
                        self._apply(ch)
                self._applied_upto = b
            later = [c.step for c in self.log if c.step > b]
            n = min(self.chunk - b % self.chunk, target - b, (min(later) - b) if later else target)
            sim.run(n)
            if sim.step % self.chunk == 0 and (sim.step // self.chunk) % self.checkpoint_every == 0:
                self._checkpoint()
        if target > self._applied_upto:
            for ch in self.log:
                if ch.step == target:
                    self._apply(ch)
            self._applied_upto = target

    def advance(self, steps: int):
        """Run ``steps`` steps in this thread."""
        if not isinstance(steps, bool) and isinstance(steps, (int, np.integer)) and steps < 0:
            raise MdgpuError("advance takes a number of steps (>= 0); use rewind to go back")
        steps = _count(steps, "advance steps", 0)
        with self._lock:
            self._forward_to(self.sim.step + steps)
            self._take_frame()

    def play(self, steps_per_frame: int | None = None):
        """Run in a background thread, ``steps_per_frame`` (default one chunk) at a time,
        until :meth:`pause`. An error of an earlier background run that nobody has seen yet
        is raised here instead of starting (see :meth:`wait`)."""
        n = self.chunk if steps_per_frame is None else _count(steps_per_frame, "steps_per_frame", 1)
        if self._thread is not None and self._thread.is_alive():
            return
        self._raise_error()
        self._stop.clear()

        def loop():
            try:
                while not self._stop.is_set():
                    with self._lock:
                        self._forward_to(self.sim.step + n)
                        self._take_frame()
                    time.sleep(0)  # let other threads (the notebook) in between frames
            except BaseException as exc:  # handed to the caller by play/pause/wait
                self._error = exc
                self._stop.set()

        self._thread = threading.Thread(target=loop, name="mdgpu-interactive", daemon=True)
        self._thread.start()

    def pause(self):
        """Stop the background run after its current frame; raises the exception (an
        MdgpuError as the run raised it) if the background run stopped on one."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
            self._thread = None
        self._raise_error()

    def wait(self, timeout: float | None = None) -> bool:
        """Block until the background run ends (it ends on an error, or on :meth:`pause`
        from another thread), at most ``timeout`` seconds (None: no limit). Raises the run's
        exception if it stopped on one; returns True when no background run is left."""
        if timeout is not None:
            timeout = _real(timeout, "timeout")
            if timeout < 0.0:
                raise MdgpuError(f"timeout must not be negative, got {timeout:g}")
        t = self._thread
        if t is not None:
            t.join(timeout)
            if t.is_alive():
                return False
            self._thread = None
        self._raise_error()
        return True

    def _raise_error(self):
        exc, self._error = self._error, None
        if exc is not None:
            raise exc

    @property
    def playing(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    # --- changes ---------------------------------------------------------------------------
    def _record(self, kind, *args):
        with self._lock:
            step = self.sim.step
            if any(c.step > step for c in self.log) or any(s > step for s in self.checkpoints):
                # A change in the past forks the timeline: the old future is kept as a branch.
                self.branches.append(Branch(log=list(self.log), checkpoints=dict(self.checkpoints),
                                            end_step=max([c.step for c in self.log] + list(self.checkpoints))))
                self.log = [c for c in self.log if c.step <= step]
                self.checkpoints = {s: c for s, c in self.checkpoints.items() if s <= step}
            ch = Change(step, kind, args)
            self.log.append(ch)
            self._apply(ch)
            self._applied_upto = step
            return ch

    def set_temperature(self, t):
        """New thermostat target (nvt, langevin, temp/rescale) from this step on; t >= 0
        (a negative target is refused, as LAMMPS's fixes refuse it, never read as "off")."""
        t = _real(t, "temperature")
        if t < 0.0:
            raise MdgpuError(f"thermostat target temperature must not be negative, got {t:g}")
        return self._record("temperature", t)

    def set_timestep(self, dt):
        dt = _real(dt, "timestep")
        if dt <= 0.0:
            raise MdgpuError("timestep must be positive")
        return self._record("timestep", dt)

    def set_pair(self, i, j, epsilon, sigma):
        """New LJ epsilon/sigma of type pair (i, j); its cutoff stays."""
        i, j = _type_index(i, self.sim), _type_index(j, self.sim)
        epsilon, sigma = _real(epsilon, "epsilon"), _real(sigma, "sigma")
        if epsilon < 0.0 or sigma <= 0.0:
            raise MdgpuError(f"epsilon must not be negative and sigma must be positive, got {epsilon:g} {sigma:g}")
        return self._record("pair", i, j, epsilon, sigma)

    def rescale_velocities(self, factor):
        factor = _real(factor, "velocity factor")
        if factor < 0.0:
            raise MdgpuError(f"velocity factor must not be negative, got {factor:g}")
        return self._record("rescale", factor)

    def thermostat(self, on: bool):
        """Switch thermostat fixes off (parked; nvt's atoms keep moving under nve) or back on."""
        return self._record("thermostat", bool(on))

    def _apply(self, ch: Change):
        sim = self.sim
        if ch.kind == "temperature":
            for f in sim.fixes + getattr(self, "_parked", []):
                if hasattr(f, "t_start"):
                    f.t_start = f.t_stop = ch.args[0]
        elif ch.kind == "timestep":
            if ch.args[0] <= 0.0:
                raise MdgpuError("timestep must be positive")
            sim.dt = ch.args[0]
        elif ch.kind == "pair":
            i, j, e, s = ch.args
            a, b = min(i, j), max(i, j)
            sim.pair.set(a, b, e, s, sim.pair.cut[a, b] if sim.pair.setflag[a, b] else None)
        elif ch.kind == "rescale":
            sim.backend.sync_to_host(sim.state)
            sim.state.v *= ch.args[0]
            sim.backend.sync_from_host(sim.state)
        elif ch.kind == "thermostat":
            from .fix.nve import FixNVE
            if not ch.args[0]:
                parked = [f for f in sim.fixes if f.style in ("nvt", "langevin", "temp/rescale")]
                sim.fixes = [f for f in sim.fixes if f not in parked]
                for f in parked:
                    if f.time_integrate:
                        sim.fixes.append(FixNVE(f.id + "__nve", f.group, f.bit))
                self._parked = getattr(self, "_parked", []) + parked
            else:
                sim.fixes = [f for f in sim.fixes if not f.id.endswith("__nve")] + getattr(self, "_parked", [])
                self._parked = []
        else:
            raise MdgpuError(f"unknown change {ch.kind}")

    # --- checkpoints and stepping backward -------------------------------------------------
    def _snapshot(self) -> _Checkpoint:
        sim, st = self.sim, self.sim.state
        sim.backend.sync_to_host(st)
        arrays = {k: getattr(st, k).copy() for k in ("x", "v", "f", "types", "ids", "image", "mask")}
        objects = copy.deepcopy({"fixes": sim.fixes, "pair": sim.pair, "dt": sim.dt,
                                 "clock": (sim._atime, sim._atimestep), "order_tracker": sim.order_tracker, "next_sort": sim._next_sort,
                                 "parked": getattr(self, "_parked", []), "applied": self._applied_upto})
        return _Checkpoint(sim.step, arrays, objects, sum(a.nbytes for a in arrays.values()))

    def _checkpoint(self):
        self.checkpoints[self.sim.step] = self._snapshot()
        while len(self.checkpoints) > self.depth:
            del self.checkpoints[min(self.checkpoints)]

    @property
    def memory_bytes(self) -> int:
        """Bytes held by checkpoints (the ring) and the chunk-start snapshot."""
        return sum(c.nbytes for c in self.checkpoints.values()) + (self._boundary.nbytes if self._boundary else 0)

    def _restore(self, ck: _Checkpoint):
        sim, st = self.sim, self.sim.state
        for k, a in ck.arrays.items():
            setattr(st, k, a.copy())
        obj = copy.deepcopy(ck.objects)
        sim.fixes, sim.pair, sim.dt = obj["fixes"], obj["pair"], obj["dt"]
        sim._atime, sim._atimestep = obj["clock"]
        sim.order_tracker, sim._next_sort = obj["order_tracker"], obj["next_sort"]
        self._parked = obj["parked"]
        self._applied_upto = min(obj["applied"], ck.step - 1)
        sim.step = ck.step
        sim.backend.sync_from_host(st)

    def rewind(self, steps: int):
        """Go back ``steps`` steps: restore the nearest checkpoint, re-run forward with the
        logged changes to exactly that step (positions bitwise equal to the first time)."""
        if not isinstance(steps, bool) and isinstance(steps, (int, np.integer)) and steps < 0:
            raise MdgpuError("rewind takes a number of steps back (>= 0)")
        steps = _count(steps, "rewind steps", 0)
        with self._lock:
            target = self.sim.step - steps
            usable = [s for s in self.checkpoints if s <= target]
            if not usable:
                oldest = min(self.checkpoints) if self.checkpoints else None
                raise MdgpuError(f"cannot rewind to step {target}: the oldest checkpoint is step {oldest}")
            self._restore(self.checkpoints[max(usable)])
            self._boundary = None
            self._forward_to(target)
            self._take_frame()

    def branch(self) -> "Interactive":
        """An independent copy that continues from now; this timeline is left untouched."""
        with self._lock:
            other = copy.copy(self)
            other.sim = self._clone_sim()
            other.log = list(self.log)
            other.branches = []
            other.checkpoints = dict(self.checkpoints)  # snapshots are never modified: share them
            other._lock = threading.RLock()
            other._thread = None
            other._stop = threading.Event()
            other._error = None
            other._parked = copy.deepcopy(getattr(self, "_parked", []))
            return other

    def _clone_sim(self):
        from .simulation import Simulation
        src = self.sim
        src.backend.sync_to_host(src.state)
        backend = type(src.backend)(src.backend.precision, getattr(src.backend, "_max_threads", None))
        sim = Simulation(copy.deepcopy(src.state), backend, pair=copy.deepcopy(src.pair), output=Output())
        sim.fixes = copy.deepcopy(src.fixes)
        sim.groups = copy.deepcopy(src.groups)
        sim.neighbor = copy.deepcopy(src.neighbor)
        sim.thermo_settings = copy.deepcopy(src.thermo_settings)
        sim.dt, sim.step, sim.sort_every = src.dt, src.step, src.sort_every
        sim.order_tracker, sim._next_sort = copy.deepcopy(src.order_tracker), src._next_sort
        sim.reporter = copy.deepcopy(src.reporter)
        sim.progress = False
        return sim

    # --- viewing ---------------------------------------------------------------------------
    def _take_frame(self):
        sim, st = self.sim, self.sim.state
        sim.backend.sync_to_host(st)
        order = np.argsort(st.ids)
        v = st.v[order]
        from .thermo import temperature
        self.frame = Frame(step=sim.step, x=st.wrapped()[0][order].astype(np.float32), types=st.types[order].copy(),
                           speed=np.linalg.norm(v, axis=1).astype(np.float32), box=st.box.lengths.copy(),
                           temperature=temperature(st, sim.units))
        if self.on_frame is not None:
            self.on_frame(self.frame)
        return self.frame


def render_png(frame: Frame, axis: int = 2, color: str = "type", size: int = 480) -> bytes:
    """A projection of the frame along ``axis`` as PNG bytes (matplotlib, Agg), coloured by
    type or speed. Works on a copied frame, so the simulation never waits for it."""
    import io

    import matplotlib
    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure
    dims = [d for d in range(3) if d != axis]
    fig = Figure(figsize=(size / 100, size / 100), dpi=100)
    ax = fig.add_axes([0, 0, 1, 1])
    c = frame.types if color == "type" else frame.speed
    ax.scatter(frame.x[:, dims[0]], frame.x[:, dims[1]], c=c, s=max(0.5, 4000.0 / max(len(frame.x), 1)),
               cmap="viridis", linewidths=0)
    ax.set_xlim(0, frame.box[dims[0]])
    ax.set_ylim(0, frame.box[dims[1]])
    ax.set_axis_off()
    ax.text(0.01, 0.99, f"step {frame.step}  T {frame.temperature:.3f}", transform=ax.transAxes, va="top", fontsize=9)
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


def render_thermo_png(history, size=(480, 160)) -> bytes:
    """The temperature history [(step, T), ...] as a small PNG line plot."""
    import io

    from matplotlib.figure import Figure
    fig = Figure(figsize=(size[0] / 100, size[1] / 100), dpi=100)
    ax = fig.add_axes([0.12, 0.25, 0.85, 0.7])
    if history:
        steps, temps = zip(*history[-500:])
        ax.plot(steps, temps, lw=1)
    ax.set_xlabel("step", fontsize=8)
    ax.set_ylabel("T", fontsize=8)
    ax.tick_params(labelsize=7)
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


def benchmark_loop(it: Interactive, frames: int = 20, steps_per_frame: int = 10, render: bool = True):
    """Headless frames per second of (run steps_per_frame steps + copy frame + render)."""
    t0 = time.perf_counter()
    for _ in range(frames):
        it.advance(steps_per_frame)
        if render:
            render_png(it.frame)
    wall = time.perf_counter() - t0
    return {"frames": frames, "steps_per_frame": steps_per_frame, "fps": frames / wall,
            "natoms": it.sim.state.natoms, "wall_s": wall}


class LiveView:
    """Jupyter view: an image updated from copied frames a few times per second (frames are
    dropped when rendering falls behind), a live temperature plot, and play/pause,
    temperature and rewind controls. Needs ipywidgets."""

    def __init__(self, it: Interactive, max_fps: float = 5.0, color: str = "type"):
        try:
            import ipywidgets as w
        except ImportError:
            raise MdgpuError("the live view needs ipywidgets (pip install ipywidgets)") from None
        self.it, self.color = it, color
        self.min_dt = 1.0 / max_fps
        self.temps = []
        self.image = w.Image(format="png")
        self.thermo_plot = w.Image(format="png")
        self.play = w.ToggleButton(description="play", value=False)
        self.temp = w.FloatSlider(description="T", min=0.1, max=5.0, step=0.05, value=1.0)
        self.back = w.Button(description="rewind 100")
        self.label = w.Label()
        self.play.observe(lambda ch: it.play() if ch["new"] else it.pause(), names="value")
        self.temp.observe(lambda ch: it.set_temperature(ch["new"]), names="value")
        self.back.on_click(lambda _: self._rewind())
        self.widget = w.VBox([w.HBox([self.play, self.temp, self.back, self.label]), self.image, self.thermo_plot])
        self._latest = None
        self._new = threading.Event()
        self._render_now(it.frame)
        # Rendering runs in its own thread from the latest copied frame: the simulation thread
        # only hands the frame over, and frames that arrive while one renders are dropped.
        self._renderer = threading.Thread(target=self._render_loop, name="mdgpu-view", daemon=True)
        self._renderer.start()
        it.on_frame = self.update

    def _rewind(self):
        was = self.it.playing
        self.it.pause()
        self.it.rewind(min(100, self.it.sim.step - min(self.it.checkpoints)))
        if was:
            self.it.play()

    def update(self, frame):
        self.temps.append((frame.step, frame.temperature))
        self._latest = frame
        self._new.set()

    def _render_loop(self):
        while True:
            self._new.wait()
            self._new.clear()
            frame = self._latest
            if frame is not None:
                self._render_now(frame)
            time.sleep(self.min_dt)

    def _render_now(self, frame):
        self.image.value = render_png(frame, color=self.color)
        self.thermo_plot.value = render_thermo_png(self.temps)
        self.label.value = f"step {frame.step}, T = {frame.temperature:.3f}"


def _real(value, what):
    """A finite real setter argument (bools and strings refused: they are caller mistakes)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise MdgpuError(f"{what} must be a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise MdgpuError(f"{what} must be finite, got {value!r}")
    return value


def _count(value, what, minimum):
    """An integer setter argument >= ``minimum`` (bools, floats and strings refused)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise MdgpuError(f"{what} must be an integer, got {value!r}")
    if value < minimum:
        raise MdgpuError(f"{what} must be at least {minimum}, got {value}")
    return int(value)


def _type_index(value, sim):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise MdgpuError(f"atom type must be an integer, got {value!r}")
    ntypes = sim.state.ntypes if sim.state is not None else 0
    if not 1 <= int(value) <= ntypes:
        raise MdgpuError(f"atom type {value} is out of range 1-{ntypes}")
    return int(value)
