"""Execute a LAMMPS input script: read, substitute, split, dispatch, locate errors.

Script flow (``include``, ``jump``, ``label``, ``next``, ``log``, ``clear``, ``quit``) lives
here because it acts on the reader, not on the simulation; everything else goes to
:class:`~mdgpu.lammps.commands.Commands`.
"""
from __future__ import annotations

import os

from ..backends import make_backend
from ..errors import InputError, MdgpuError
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


class _Quit(Exception):
    pass


class ScriptRunner:
    """Runs commands from files or strings against one Simulation (a new one after clear)."""

    def __init__(self, sim: Simulation, variables: Variables, skip_runs=False, protect=()):
        self.vars = variables
        self.skip_runs = skip_runs
        self.protect = list(protect)
        self._attach(sim)
        variables.thermo = self._thermo_keyword
        self.frames: list[_Frame] = []
        self.skip_next_jump = False

    def _attach(self, sim):
        self.sim = sim
        sim.reporter = LammpsThermo()
        sim.order_tracker = LammpsStorageOrder()
        sim.variables = self.vars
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
    def _load(self, path):
        try:
            with open(path) as fh:
                text = fh.read()
        except OSError as exc:
            raise MdgpuError(f"cannot open input script {path}: {exc.strerror}") from None
        self.protect.append(os.path.abspath(path))
        self.commands.protect = tuple(self.protect)
        return list(logical_lines(text, path))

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
        except _Quit:
            self.frames = []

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
            raise InputError(line.file, line.number, first, str(exc)) from None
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
            raise InputError(line.file, line.number, cmd, str(exc)) from None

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
            for k, ln in enumerate(fr.lines):
                words = strip_comment(ln.text).split()
                if len(words) == 2 and words[0] == "label" and words[1] == args[1]:
                    fr.pc = k + 1
                    return
            raise MdgpuError(f"label {args[1]} not found in {fr.path}")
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
        out = self.sim.output
        if out.log is not None:
            out.log.close()
            out.log = None
        if args[0] == "none":
            return
        for p in self.protect:
            if os.path.exists(args[0]) and os.path.samefile(args[0], p):
                raise MdgpuError(f"log file {args[0]} is an input file; refusing to overwrite it")
        try:
            out.log = open(args[0], "a" if len(args) == 2 else "w")
        except OSError as exc:
            raise MdgpuError(f"cannot open log file {args[0]}: {exc.strerror}") from None

    def flow_clear(self, args, line):
        if args:
            raise MdgpuError("clear takes no arguments")
        if getattr(self, "python_driven", False):
            raise MdgpuError("clear cannot replace a Simulation driven from Python; make a new one "
                             "(Simulation.from_string) instead")
        old = self.sim
        for d in old.dumps:
            d.close()
        fresh = Simulation(None, old.backend, output=old.output)
        fresh.progress = old.progress
        self.cleared = getattr(self, "cleared", []) + [old]
        self._attach(fresh)

    def flow_quit(self, args, line):
        raise _Quit()


def _command_line_vars(variables: Variables, given):
    for name, value in (given or {}).items():
        values = list(value) if isinstance(value, (list, tuple)) else [str(value)]
        variables.define(name, "index", [str(v) for v in values])


def run_script(path, variables=None, backend="auto", precision="double", threads=None,
               screen=False, log=None, skip_runs=False, progress=None, echo="log", unbuffered=False):
    """Run the script at ``path`` and return its Simulation (see Simulation.from_lammps).

    After a ``clear`` the returned Simulation is the one the script built last; the earlier
    ones are in ``sim.script_runner.cleared``."""
    be = make_backend(backend, precision, threads)
    output = lmplog.Output.open(screen=screen, log_path=log, protect=[path], echo=echo, unbuffered=unbuffered)
    sim = Simulation(None, be, output=output)
    sim.progress = progress
    vs = Variables()
    _command_line_vars(vs, variables)
    runner = ScriptRunner(sim, vs, skip_runs=skip_runs, protect=[os.path.abspath(path)])
    try:
        runner.run_file(path)
    except BaseException:
        runner.sim.close()
        output.close()
        raise
    output.flush()
    runner.sim.script_runner = runner
    return runner.sim


def run_string(text, variables=None, backend="auto", precision="double", threads=None,
               screen=False, log=None, skip_runs=False, progress=None, echo="log", unbuffered=False,
               label="<string>"):
    """Run LAMMPS commands given as a string; the Simulation they leave (Simulation.from_string)."""
    if not isinstance(text, str):
        raise MdgpuError(f"from_string takes a string, got {type(text).__name__}")
    be = make_backend(backend, precision, threads)
    output = lmplog.Output.open(screen=screen, log_path=log, echo=echo, unbuffered=unbuffered)
    sim = Simulation(None, be, output=output)
    sim.progress = progress
    vs = Variables()
    _command_line_vars(vs, variables)
    runner = ScriptRunner(sim, vs, skip_runs=skip_runs)
    try:
        runner.run_text(text if text.endswith("\n") else text + "\n", label)
    except BaseException:
        runner.sim.close()
        output.close()
        raise
    output.flush()
    runner.sim.script_runner = runner
    return runner.sim


def runner_for(sim):
    """A script runner executing commands on an existing Simulation (Simulation.command)."""
    vs = sim.variables if isinstance(sim.variables, Variables) else Variables()
    runner = ScriptRunner(sim, vs)
    runner.python_driven = True
    return runner


FRONTENDS["lammps"] = run_script
FRONTENDS["lammps_string"] = run_string
FRONTENDS["lammps_runner"] = runner_for
