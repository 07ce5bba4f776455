"""Execute a LAMMPS input script: read, substitute, split, dispatch, locate errors.

Script flow (``include``, ``jump``, ``label``, ``next``, ``log``, ``clear``, ``quit``) lives
here because it acts on the reader, not on the simulation; everything else goes to
:class:`~mdgpu.lammps.commands.Commands`.
"""
from __future__ import annotations

import os

from ..backends import make_backend
from .. import signals
from .. import errors, parse
from ..errors import InputError, MdgpuError, internal_error_line, located, os_reason, read_text
from ..simulation import FRONTENDS, Simulation
from . import log as lmplog
from .storage_order import LammpsStorageOrder
from .thermo_output import LammpsThermo, ThermoContext
from .commands import LAMMPS_COMMANDS, Commands
from .reader import Line, logical_lines, split_words, strip_comment, substitute
from .variables import Variables

FLOW = ("include", "jump", "label", "next", "log", "clear", "quit")


class _Frame:
    def __init__(self, path, lines):
        self.path, self.lines, self.pc = path, lines, 0
        self._labels = None

    def label_line(self, name):
        """Index of the first ``label NAME`` line, or None. The labels are found in one pass
        over the lines at the first jump (a pass per jump made loops quadratic in long files)."""
        if self._labels is None:
            self._labels = {}
            for k, ln in enumerate(self.lines):
                words = strip_comment(ln.text).split()
                if len(words) == 2 and words[0] == "label":
                    self._labels.setdefault(words[1], k)
        return self._labels.get(name)


class _Quit(Exception):
    def __init__(self, status=0):
        super().__init__(status)
        self.status = status


class ScriptRunner:
    """Runs commands from files or strings against one Simulation (a new one after clear)."""

    def __init__(self, sim: Simulation, variables: Variables, skip_runs=False, protect=()):
        self.vars = variables
        self.skip_runs = skip_runs
        # Every file the script has read (scripts, includes, data files): no output may open
        # one of them. One list, shared with the commands and the simulation, kept across clear.
        self.protect = list(os.path.abspath(p) for p in protect)
        self._attach(sim)
        variables.thermo = self._thermo_keyword
        self.frames: list[_Frame] = []
        self.skip_next_jump = False

    def _attach(self, sim):
        self.sim = sim
        sim.reporter = LammpsThermo()
        sim.order_tracker = LammpsStorageOrder()
        sim.variables = self.vars
        sim.protect = self.protect  # fixes that write files open them through textout.open_output
        self.vars.sim = sim  # computes, fixes and groups for c_/f_ references and group functions
        self.commands = Commands(sim, self.vars, skip_runs=self.skip_runs, protect=self.protect)
        # run every M "cmd" ...: the commands go through execute(), located at the run line
        self.commands.run_script_line = lambda text: self.execute(Line(self._line.file, self._line.number, text))

    def thermo_value(self, name):
        """A thermo keyword's value now, for Simulation.get_thermo (LAMMPS's get_thermo)."""
        if name not in lmplog.THERMO_KEYWORDS:
            raise MdgpuError(f"get_thermo: unknown thermo keyword {name}")
        return self._thermo_keyword(name)

    def _thermo_keyword(self, name):
        sim = self.sim
        st = sim.state
        if name == "step":
            return float(sim.step)
        if st is None:
            raise MdgpuError(f"variable uses thermo keyword {name} before the box is defined")
        if name not in lmplog.THERMO_KEYWORDS:
            raise MdgpuError(f"invalid thermo keyword {name!r} in variable formula")
        # During thermo output: this step's values; otherwise the keywords the state alone
        # gives (the same ThermoContext computes them), and energies from the last printed row.
        ctx = getattr(sim, "_thermo_ctx", None) or ThermoContext(sim, getattr(sim, "force_result", None))
        try:
            return float(ctx.value(name))
        except MdgpuError:
            if name in sim.last:
                return float(sim.last[name])
        raise MdgpuError(f"thermo keyword {name} in a variable is only available after a run prints it")

    # --- reading ---------------------------------------------------------------------
    def _load(self, path, what="input script"):
        text = read_text(path, what)
        self.protect_file(path)
        return list(logical_lines(text, path))

    def protect_file(self, path):
        """Add a file the script reads to the files no output may overwrite."""
        path = os.path.abspath(path)
        if path not in self.protect:
            self.protect.append(path)

    def run_text(self, text: str, file: str):
        self._run_frames([_Frame(file, list(logical_lines(text, file)))])

    def run_file(self, path: str):
        self._run_frames([_Frame(path, self._load(path))])

    def _run_frames(self, frames):
        self.frames = frames
        try:
            while self.frames:
                fr = self.frames[-1]
                if fr.pc >= len(fr.lines):
                    self.frames.pop()
                    continue
                line = fr.lines[fr.pc]
                fr.pc += 1
                self.execute(line)
        except _Quit as q:
            self.frames = []
            self.sim.quit_status = q.status  # the exit status of `quit N` (mdgpu run / lmp's)
        except MdgpuError as exc:
            # The ERROR line goes into the log whoever drives the script (command line or
            # Simulation.command / file from Python), once.
            if not getattr(exc, "_mdgpu_logged", False):
                self.sim.output.error(str(exc))
                exc._mdgpu_logged = True
            raise

    def execute(self, line):
        self._line = line
        raw = strip_comment(line.text).strip()
        self.sim.output.echo(line.text.rstrip())
        if not raw:
            return
        first = raw.split()[0]
        try:
            # label lines are not substituted (LAMMPS skips them while searching too)
            text = substitute(raw, self.vars.text, self.vars.evaluate_formula) if "$" in raw and first != "label" else raw
            if text != raw:
                self.sim.output.echo(text)
            words = split_words(text)
        except MdgpuError as exc:
            raise located(line.file, line.number, first, exc) from None
        if not words:
            return
        cmd, args = words[0], words[1:]
        try:
            if cmd in FLOW:
                getattr(self, "flow_" + cmd)(args, line)
                return
            handler = getattr(self.commands, "cmd_" + cmd, None) if cmd.isidentifier() else None
            if handler is None:
                if cmd in LAMMPS_COMMANDS:
                    raise MdgpuError(f"command {cmd} is not supported by mdgpu")
                raise MdgpuError(f"unknown command {cmd}")
            handler(args)
        except (InputError, _Quit):
            raise
        except MdgpuError as exc:
            raise located(line.file, line.number, cmd, exc) from None
        except BrokenPipeError:
            raise
        except OSError as exc:  # a write the command's own checks did not expect to fail
            where = f" ({exc.filename})" if exc.filename else ""
            raise InputError(line.file, line.number, cmd, f"I/O error{where}: {os_reason(exc)}") from None

    # --- flow commands ---------------------------------------------------------------
    def flow_include(self, args, line):
        if len(args) != 1:
            raise MdgpuError("include takes one file name")
        if len(self.frames) > 50:
            raise MdgpuError("include files nest more than 50 deep (an include loop?)")
        self.frames.append(_Frame(args[0], self._load(args[0])))

    def flow_label(self, args, line):
        if len(args) != 1:
            raise MdgpuError("label takes one name")

    def flow_jump(self, args, line):
        if not 1 <= len(args) <= 2:
            raise MdgpuError("usage: jump SELF|FILE [label]")
        if self.skip_next_jump:
            self.skip_next_jump = False  # a next command ran out of values: the loop ends here
            return
        fr = self.frames[-1]
        if args[0] != "SELF":
            lines = self._load(args[0])
            fr = self.frames[-1] = _Frame(args[0], lines)
        if len(args) == 2:
            k = fr.label_line(args[1])
            if k is None:
                raise MdgpuError(f"label {args[1]} not found in {fr.path}")
            fr.pc = k + 1
            return
        fr.pc = 0

    def flow_next(self, args, line):
        if not args:
            raise MdgpuError("usage: next VARIABLE ...")
        exhausted = [not self.vars.next(name) for name in args]
        if any(exhausted):
            for name, done in zip(args, exhausted):
                if not done:
                    self.vars.define(name, "delete", [])
            self.skip_next_jump = True

    def flow_log(self, args, line):
        if not 1 <= len(args) <= 2 or (len(args) == 2 and args[1] != "append"):
            raise MdgpuError("usage: log FILE|none [append]")
        # A log never truncates a file the script names for reading, even one it reads later
        # (outputs such as write_data may make a file the script goes on to read).
        protect = self.protect + [p for p in getattr(self, "log_protect", ()) if p not in self.protect]
        self.sim.output.open_log(None if args[0] == "none" else args[0], len(args) == 2, protect)

    def flow_clear(self, args, line):
        if args:
            raise MdgpuError("clear takes no arguments")
        if getattr(self, "python_driven", False):
            raise MdgpuError("clear cannot replace a Simulation driven from Python; make a new one "
                             "(Simulation.from_string) instead")
        old = self.sim
        for d in old.dumps:
            d.close()
        old.output.flush_lines = False  # thermo_modify flush is a setting clear resets
        fresh = Simulation(None, old.backend, output=old.output)
        fresh.progress = old.progress
        self.cleared = getattr(self, "cleared", []) + [old]
        self._attach(fresh)

    def flow_quit(self, args, line):
        """``quit [status]``: stop reading the script; the process exits with ``status``."""
        if len(args) > 1:
            raise MdgpuError(f"Illegal quit command: expected 0 or 1 argument but found {len(args)}")
        raise _Quit(parse.integer(args[0], "quit status") if args else 0)


def _command_line_vars(variables: Variables, given):
    for name, value in (given or {}).items():
        values = list(value) if isinstance(value, (list, tuple)) else [str(value)]
        variables.define(name, "index", [str(v) for v in values])


def completed_step(sim) -> int:
    """The last step whose thermo row and dump frames are all written (a signal can stop a
    step half way: its outputs then are not promised)."""
    step = sim.step
    if sim.state is None:
        return step
    if any(d.due(step) for d in sim.dumps if hasattr(d, "due")):
        return step - 1
    try:
        due = sim._thermo_due(step, sim.end_step)
    except Exception:
        due = False
    if due and getattr(sim, "_last_output", (None,))[0] != step:
        return step - 1
    return step


def _in_run(exc):
    """True when ``exc`` came out of a run's loop (Simulation._run is on its traceback)."""
    tb = exc.__traceback__
    while tb is not None:
        if tb.tb_frame.f_code is Simulation._run.__code__:
            return True
        tb = tb.tb_next
    return False


def _close_run_block(sim, step):
    """A run stopped by a signal: its ``Loop time of`` line, so log readers (LAMMPS's
    lammps.formats.LogFile, lammps-logfile) take the rows written as a run."""
    t0 = getattr(sim, "_loop_t0", None)
    if t0 is None or sim.state is None:
        return
    import time
    nsteps = max(step - getattr(sim, "_run_start", step), 0)
    try:
        sim.output.print(f"Loop time of {time.perf_counter() - t0:.6g} on {sim.backend.nthreads} procs "
                         f"for {nsteps} steps with {sim.state.natoms} atoms (stopped by a signal)")
    except (MdgpuError, OSError):
        pass


def _where(runner):
    line = getattr(runner, "_line", None)
    if line is None:
        return "mdgpu"
    words = strip_comment(line.text).split()
    return f"{line.file}:{line.number}: {words[0] if words else ''}"


def _record_failure(runner, output, exc):
    """Before a failing script's outputs close: its ERROR line into the log (the command line
    prints the same line on the screen); a signal is told where and at which step it came."""
    if isinstance(exc, KeyboardInterrupt) or isinstance(exc, signals.Stop):
        sim = runner.sim
        step = completed_step(sim)
        if _in_run(exc):
            _close_run_block(sim, step)
        if isinstance(exc, signals.Stop):
            sig = signals.NAMES.get(exc.signum, str(exc.signum))
            exc.message = f"{_where(runner)}: {exc.verb} by {sig} at step {step}"
            output.error(exc.message)
        else:
            output.error(f"{_where(runner)}: interrupted at step {step}")
    elif isinstance(exc, MdgpuError):
        if not getattr(exc, "_mdgpu_logged", False):
            output.error(str(exc))
    elif isinstance(exc, BrokenPipeError):
        output.error("mdgpu: standard output closed (broken pipe)")
    elif isinstance(exc, Exception) and errors.CRASH_REPORTS:
        output.error(internal_error_line(exc))


def _close_after_failure(runner, output):
    # Closing flushes: on a full disk that fails too, and must not hide the first error.
    for close in (runner.sim.close, output.close):
        try:
            close()
        except (MdgpuError, OSError):
            pass


def run_script(path, variables=None, backend="auto", precision="double", threads=None,
               screen=False, log=None, skip_runs=False, progress=None, echo="log", unbuffered=False,
               max_memory=None):
    """Run the script at ``path`` and return its Simulation (see Simulation.from_lammps).

    After a ``clear`` the returned Simulation is the one the script built last; the earlier
    ones are in ``sim.script_runner.cleared``."""
    be = make_backend(backend, precision, threads)
    # The log opens before the script runs: it must not be a file the script will read; nor
    # may any output the script opens before reading a file it names literally.
    reads = [os.path.abspath(path), *files_read(path)]
    return _execute(be, reads, [os.path.abspath(path)], lambda runner: runner.run_file(path), variables,
                    screen, log, skip_runs, progress, echo, unbuffered, max_memory)


def run_string(text, variables=None, backend="auto", precision="double", threads=None,
               screen=False, log=None, skip_runs=False, progress=None, echo="log", unbuffered=False,
               label="<string>", max_memory=None):
    """Run LAMMPS commands given as a string; the Simulation they leave (Simulation.from_string)."""
    if not isinstance(text, str):
        raise MdgpuError(f"from_string takes a string, got {type(text).__name__}")
    be = make_backend(backend, precision, threads)
    reads = files_read(None, text)
    text = text if text.endswith("\n") else text + "\n"
    return _execute(be, reads, (), lambda runner: runner.run_text(text, label), variables,
                    screen, log, skip_runs, progress, echo, unbuffered, max_memory)


def _execute(be, reads, protect, go, variables, screen, log, skip_runs, progress, echo, unbuffered,
             max_memory):
    """The Simulation that ``go(runner)`` leaves, run with its output opened first (not
    truncating the files in ``reads``) and the script's outputs kept off ``protect``; a
    failure is logged and the outputs closed before it propagates."""
    output = lmplog.Output.open(screen=screen, log_path=log, protect=reads, echo=echo,
                                unbuffered=unbuffered)
    sim = Simulation(None, be, output=output, max_memory=max_memory)
    sim.progress = progress
    vs = Variables()
    _command_line_vars(vs, variables)
    runner = ScriptRunner(sim, vs, skip_runs=skip_runs, protect=protect)
    runner.log_protect = reads
    try:
        go(runner)
    except BaseException as exc:
        _record_failure(runner, output, exc)
        _close_after_failure(runner, output)
        raise
    output.flush()
    runner.sim.script_runner = runner
    return runner.sim


READS = {"include": 0, "read_data": 0, "read_restart": 0, "read_dump": 0, "jump": 0, "molecule": 1}


def files_read(path, text=None, depth=0, seen=None):
    """The files a script names literally in include / read_data / jump ... (and, through the
    includes, theirs): what a log opened before the script runs must not truncate. Names
    built from variables are known only when read; the outputs opened later check those."""
    seen = set() if seen is None else seen
    if text is None:
        if depth > 20 or path in seen:
            return []
        seen.add(path)
        try:
            text = read_text(path, "input script")
        except MdgpuError:
            return []
    found = []
    for line in logical_lines(text, path or "<string>"):
        words = strip_comment(line.text).split()
        if len(words) < 2 or words[0] not in READS or len(words) <= 1 + READS[words[0]]:
            continue
        name = words[1 + READS[words[0]]].strip("'\"")
        if "$" in name or name == "SELF" or not os.path.isfile(name):
            continue
        found.append(os.path.abspath(name))
        if words[0] in ("include", "jump"):
            found += files_read(name, None, depth + 1, seen)
    return found


def runner_for(sim):
    """A script runner executing commands on an existing Simulation (Simulation.command)."""
    vs = sim.variables if isinstance(sim.variables, Variables) else Variables()
    runner = ScriptRunner(sim, vs)
    runner.python_driven = True
    return runner


FRONTENDS["lammps"] = run_script
FRONTENDS["lammps_string"] = run_string
FRONTENDS["lammps_runner"] = runner_for
