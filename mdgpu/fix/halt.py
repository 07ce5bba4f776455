"""``fix ID GROUP halt N attribute operator value [error hard|soft|continue] [message yes|no]
[path P]``: every N steps (end_of_step, and in minimize) compare an attribute with a value and
stop the run when the condition holds, as LAMMPS's fix halt. Attributes: ``v_name`` (an
equal-style variable), ``tlimit`` (seconds since the run began, checked at LAMMPS's projected
steps), ``diskfree`` (MB free at ``path``), ``bondmax`` (0: mdgpu has no bonds). error hard:
LAMMPS's error with the message; soft (default): the run stops before its next step and later
runs are skipped; continue: only this run stops. The group is ignored, as LAMMPS.
"""
from __future__ import annotations

import os
import time

from .. import parse
from ..errors import MdgpuError
from ..styles import fix_style
from .base import Fix

OPERATORS = ("<", "<=", ">", ">=", "==", "!=", "|^")


def _fmt(value):
    """A double as fmt's "{}" writes it (shortest round trip, no trailing .0)."""
    text = repr(float(value))
    return text[:-2] if text.endswith(".0") else text


def holds(op, a, b) -> bool:
    """Whether ``a op b`` holds (LAMMPS's operators; |^ is exclusive or of non-zero)."""
    if op == "<":
        return a < b
    if op == "<=":
        return a <= b
    if op == ">":
        return a > b
    if op == ">=":
        return a >= b
    if op == "==":
        return a == b
    if op == "!=":
        return a != b
    return (a == 0.0) != (b == 0.0)


@fix_style("halt")
class FixHalt(Fix):
    # LAMMPS also checks during minimize (min_post_force); mdgpu's minimizer does not call it

    def __init__(self, fix_id, group, bit, nevery, attribute, op, value, eflag="soft", message=True, path="."):
        super().__init__(fix_id, group, bit)
        self.nevery, self.attribute, self.op, self.value = nevery, attribute, op, value
        self.eflag, self.message, self.path = eflag, message, path

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        if len(args) < 4:
            raise MdgpuError("Illegal fix halt command: missing argument(s)")
        nevery = parse.integer(args[0], "fix halt N")
        if nevery <= 0:
            raise MdgpuError("Illegal fix halt command: nevery must be > 0")
        attribute = args[1]
        if attribute not in ("tlimit", "diskfree", "bondmax") and not attribute.startswith("v_"):
            raise MdgpuError(f"Unknown fix halt keyword {attribute}")
        op = args[2]
        if op not in OPERATORS:
            raise MdgpuError(f"Invalid fix halt operator {op}")
        value = parse.number(args[3])
        eflag, message, path = "soft", True, "."
        k = 4
        while k < len(args):
            key = args[k]
            if key in ("error", "message", "path"):
                if k + 2 > len(args):
                    raise MdgpuError(f"Illegal fix halt {key} command: missing argument(s)")
                word = args[k + 1]
                if key == "error":
                    if word not in ("hard", "soft", "continue"):
                        raise MdgpuError(f"Unknown fix halt error condition {key}")
                    eflag = word
                elif key == "message":
                    message = parse.yesno(word, "message")
                else:
                    path = word[1:-1] if len(word) > 1 and word[0] in "'\"" and word[-1] == word[0] else word
                k += 2
            else:
                raise MdgpuError(f"Unknown fix halt keyword {key}")
        return cls(fix_id, group, bit, nevery, attribute, op, value, eflag, message, path)

    def at_definition(self, sim, spacing=None):
        self._check_variable(sim)

    def _check_variable(self, sim):
        if self.attribute.startswith("v_"):
            name = self.attribute[2:]
            vs = sim.variables
            if vs is None or not vs.exists(name):
                raise MdgpuError(f"Could not find fix halt variable name {name}")
            if not vs.is_equal_style(name):
                raise MdgpuError("Fix halt variable is not equal-style variable")

    def setup(self, sim):
        self._check_variable(sim)
        if self.attribute == "diskfree" and self._diskfree() < 0.0:
            raise MdgpuError("Disk limit not supported by OS or illegal path")
        self.nextstep = (sim.step // self.nevery) * self.nevery + self.nevery
        self.firststep = sim.step
        self.tratio = 0.5
        self.t0 = time.perf_counter()

    def _diskfree(self):
        try:
            fs = os.statvfs(self.path)
        except OSError:
            return -1.0
        return fs.f_bavail * fs.f_bsize / 1048576.0

    def _tlimit(self, sim):
        """Seconds since the run began; projects the next check as LAMMPS (half way first)."""
        cpu = time.perf_counter() - self.t0
        if cpu < self.value:
            elapsed = sim.step - self.firststep
            final = self.firststep + int(self.tratio * self.value / cpu * elapsed) if cpu > 0 else sim.step
            self.nextstep = (final // self.nevery) * self.nevery + self.nevery
            if self.nextstep == sim.step:
                self.nextstep += self.nevery
            self.tratio = 1.0
        return cpu

    def end_of_step(self, sim):
        if self.attribute == "tlimit":
            if sim.step != self.nextstep:
                return
            value = self._tlimit(sim)
        elif self.attribute == "diskfree":
            value = self._diskfree()
        elif self.attribute == "bondmax":
            value = 0.0
        else:
            sim.backend.sync_to_host(sim.state)  # the variable may read per-atom state
            for comp in sim.computes.values():
                comp.clear()
            value = float(sim.variables.equal(self.attribute[2:]))
        if not holds(self.op, value, self.value):
            return
        text = f"Fix halt condition for fix-id {self.id} met on step {sim.step} with value {_fmt(value)}"
        if self.eflag == "hard":
            raise MdgpuError(text)
        if self.message:
            sim.output.print(text)
        sim.timeout.force()

    def post_run(self, sim):
        if self.eflag == "continue":
            sim.timeout.reset()
