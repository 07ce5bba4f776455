"""``fix ID GROUP print N|v_name string [file F | append F] [screen yes|no] [title T]``:
LAMMPS's fix print. Every N steps (or on the steps an equal-style variable returns) the
string, with ``$x``, ``${name}`` and ``$(expr)`` substituted then, goes to the screen/log and
the file. Substitution goes through ``sim.variables`` (the front end's Variables); thermo
keywords there read this step's energies and the host state, which is copied from the
backend on print steps only.
"""
from __future__ import annotations

from ..compute.base import NOTHING, Demand
from ..errors import MdgpuError
from ..styles import fix_style
from .base import Fix


@fix_style("print")
class FixPrint(Fix):
    style = "print"

    def __init__(self, fix_id, group, bit, nevery, var, text, file=None, append=False, screen=True,
                 title=None):
        super().__init__(fix_id, group, bit)
        self.nevery, self.var, self.text = nevery, var, text
        self.file, self.append, self.screen, self.title = file, append, screen, title
        self.fp = None
        self.next_print = None

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        if len(args) < 2:
            raise MdgpuError("Illegal fix print command: missing argument(s)")
        var = None
        if args[0].startswith("v_"):
            var, nevery = args[0][2:], 1
        else:
            try:
                nevery = int(args[0])
            except ValueError:
                raise MdgpuError(f"Expected integer parameter instead of '{args[0]}' in input script "
                                 "or data file") from None
            if nevery <= 0:
                raise MdgpuError(f"Illegal fix print nevery value {nevery}; must be > 0")
        opts = dict(file=None, append=False, screen=True, title=None)
        k = 2
        while k < len(args):
            key = args[k]
            if key not in ("file", "append", "screen", "title"):
                raise MdgpuError(f"Unknown fix print keyword: {key}")
            if k + 1 >= len(args):
                raise MdgpuError(f"Illegal fix print {key} command: missing argument(s)")
            arg = args[k + 1]
            if key in ("file", "append"):
                opts["file"], opts["append"] = arg, key == "append"
            elif key == "screen":
                if arg not in ("yes", "no", "on", "off", "true", "false"):
                    raise MdgpuError(f"Expected boolean parameter instead of '{arg}' in input script or data file")
                opts["screen"] = arg in ("yes", "on", "true")
            else:
                opts["title"] = arg
            k += 2
        return cls(fix_id, group, bit, nevery, var, args[1], **opts)

    def at_definition(self, sim, lattice_scale=None):
        if self.file is None:
            return
        try:
            self.fp = open(self.file, "a" if self.append else "w")
        except OSError as exc:
            raise MdgpuError(f"Cannot open fix print file {self.file}: {exc.strerror}") from None
        self.fp.write((self.title if self.title is not None else f"# Fix print output for fix {self.id}") + "\n")
        self.fp.flush()

    def _timestep_variable(self, sim):
        vs = sim.variables
        nxt = int(vs.equal(self.var))
        if nxt <= sim.step:
            raise MdgpuError("Fix print timestep variable returned a bad timestep")
        return nxt

    def setup(self, sim):
        """LAMMPS's init (the next print step) and setup (print now when due)."""
        if self.var is not None:
            vs = sim.variables
            if vs is None or not vs.exists(self.var):
                raise MdgpuError("Variable name for fix print timestep does not exist")
            if not vs.is_equal_style(self.var):
                raise MdgpuError("Variable for fix print timestep is invalid style")
            self.next_print = self._timestep_variable(sim)
        elif sim.step % self.nevery:
            self.next_print = (sim.step // self.nevery) * self.nevery + self.nevery
        else:
            self.next_print = sim.step
        self.end_of_step(sim)

    def demand_at(self, sim, step):
        # The string may name pe or press through a variable: energy and virial on print steps.
        return Demand(energy=True, virial=True) if step == self.next_print else NOTHING

    def end_of_step(self, sim):
        if sim.step != self.next_print:
            return
        sim.backend.sync_to_host(sim.state)
        line = sim.variables.substitute(self.text) if sim.variables is not None else self.text
        if self.var is not None:
            self.next_print = self._timestep_variable(sim)
        else:
            self.next_print = (sim.step // self.nevery) * self.nevery + self.nevery
        if self.screen:
            sim.output.print(line)
        if self.fp is not None:
            self.fp.write(line + "\n")
            self.fp.flush()

    def close(self):
        if self.fp is not None:
            self.fp.close()
            self.fp = None
