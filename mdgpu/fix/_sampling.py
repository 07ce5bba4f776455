"""What the Nevery/Nrepeat/Nfreq averaging fixes (ave/time, ave/histo, ave/correlate,
ave/atom, ave/chunk) share: LAMMPS's checks of the three numbers, the sampling window
(``nvalid``/``irepeat``: Nrepeat samples Nevery apart ending on each multiple of Nfreq),
and the output file (header of title1..3, overwrite, numbers as C's printf).
"""
from __future__ import annotations

from ..compute.base import NOTHING
from ..errors import MdgpuError
from ._values import next_valid


def lammps_int(word):
    """An integer parameter, with LAMMPS's refusal."""
    try:
        return int(word)
    except ValueError:
        raise MdgpuError(f"Expected integer parameter instead of '{word}' in input script or data file") from None


def lammps_float(word):
    """A floating-point parameter, with LAMMPS's refusal."""
    try:
        return float(word)
    except ValueError:
        raise MdgpuError(f"Expected floating point parameter instead of '{word}' in input script "
                         "or data file") from None


def c_format(fmt, value):
    """One value with a C format (``%g`` and friends; Python's % has C's semantics)."""
    return fmt % value


def shortest(x: float) -> str:
    """A double as LAMMPS's fmt "{}" prints it: the shortest round-trip digits, no ".0"."""
    s = repr(float(x))
    return s[:-2] if s.endswith(".0") else s


def window_numbers(style, args, nmin=4):
    """Nevery, Nrepeat, Nfreq: the first three words of fix ``style``'s ``args``, which need
    at least ``nmin`` words."""
    if len(args) < nmin:
        raise MdgpuError(f"Illegal fix {style} command: missing argument(s)")
    return tuple(lammps_int(w) for w in args[:3])


def check_window(style, nevery, nrepeat, nfreq):
    """LAMMPS's refusals of Nevery, Nrepeat, Nfreq in fix ``style``."""
    if nevery <= 0:
        raise MdgpuError(f"Illegal fix {style} nevery value: {nevery}")
    if nrepeat <= 0:
        raise MdgpuError(f"Illegal fix {style} nrepeat value: {nrepeat}")
    if nfreq <= 0:
        raise MdgpuError(f"Illegal fix {style} nfreq value: {nfreq}")
    if nfreq % nevery or nrepeat * nevery > nfreq:
        raise MdgpuError(f"Inconsistent fix {style} nevery/nrepeat/nfreq values")


def ave_mode(style, args, k, unknown):
    """(mode, Nwindow, words past the mode) of ``ave one|running|window M`` whose keyword is
    args[k]; ``unknown``: the refusal of another mode, with ``{}`` for it."""
    arg = args[k + 1]
    if arg not in ("one", "running", "window"):
        raise MdgpuError(unknown.format(arg))
    if arg != "window":
        return arg, 0, 0
    if k + 2 >= len(args):
        raise MdgpuError(f"Illegal fix {style} ave window command: missing argument(s)")
    n = lammps_int(args[k + 2])
    if n <= 0:
        raise MdgpuError(f"Illegal fix {style} ave window argument {n}; must be > 0")
    return arg, n, 1


def values_demand(sim, values):
    """What the step's force evaluation must produce for global inputs ``values``."""
    d = NOTHING
    for v in values:
        d = d | v.demand(sim)
    return d


class SamplingWindow:
    """Mixin of a fix with ``nevery``, ``nrepeat``, ``nfreq``, ``nvalid`` (the next sampling
    step), ``irepeat`` (samples taken in the current window) and ``startstep``; the fix's
    ``_sample_demand(sim)`` is what a sample needs from the step's force evaluation."""
    startstep = 0

    def setup(self, sim):
        self._catch_up(sim)
        self.end_of_step(sim)

    def demand_at(self, sim, step):
        return self._sample_demand(sim) if step == self.nvalid else NOTHING

    def _next_valid(self, step):
        return next_valid(step, self.nevery, self.nrepeat, self.nfreq, self.startstep)

    def _catch_up(self, sim):
        """The step moved without this fix (reset_timestep, minimize): restart the window."""
        if self.nvalid < sim.step:
            self.irepeat = 0
            self.nvalid = self._next_valid(sim.step)

    def _window_done(self, step) -> bool:
        """Counts the sample of ``step`` and schedules the next one; True when it closed the
        window (the Nfreq step), False while samples remain."""
        self.irepeat += 1
        if self.irepeat < self.nrepeat:
            self.nvalid += self.nevery
            return False
        self.irepeat = 0
        self.nvalid = step + self.nfreq - (self.nrepeat - 1) * self.nevery
        return True


class OutputFile:
    """Mixin of a fix writing a file ``fp`` (None = no file) whose header ends at
    ``filepos`` (what ``overwrite`` rewinds to)."""
    fp = None

    def _open_output(self, style, path, append, titles, defaults):
        """Opens ``path`` and writes a header line per default (a title given replaces it)."""
        try:
            self.fp = open(path, "a" if append else "w")
        except OSError as exc:
            raise MdgpuError(f"Cannot open fix {style} file {path}: {exc.strerror}") from None
        lines = [t if t is not None else d for t, d in zip(titles, defaults)]
        self.fp.write("\n".join(lines) + "\n")
        self.fp.flush()
        self.filepos = self.fp.tell()

    def _rewind(self):
        """Back to the end of the header with ``overwrite`` (the block replaces the last)."""
        if self.overwrite:
            self.fp.seek(self.filepos)
            self.fp.truncate()

    def close(self):
        if self.fp is not None:
            self.fp.close()
            self.fp = None
