"""A text sink for screen and log: ``print`` goes to both, ``echo`` to the log only.

Also the one way outputs open (:func:`open_output`): a file the script reads (``protect``)
is never opened for writing, and failures are one-line errors."""
from __future__ import annotations

import os
import sys

from .errors import MdgpuError, OutputError, os_reason
from .signals import critical

_CRITICAL = critical()


def is_input(path, protect) -> bool:
    """True when ``path`` names one of the files in ``protect`` (the script's inputs)."""
    if not os.path.exists(path):
        return False
    for p in protect:
        try:
            if os.path.exists(p) and os.path.samefile(path, p):
                return True
        except OSError:
            continue
    return False


def open_output(path, what, protect=(), mode="w", buffering=-1):
    """Open the output file ``path`` (``what``: log, dump, ...), refusing an input file."""
    if is_input(path, protect):
        raise OutputError(f"{what} file {path} is an input file; refusing to overwrite it")
    try:
        return open(path, mode, buffering=buffering)
    except OSError as exc:
        raise OutputError(f"cannot open {what} file {path}: {os_reason(exc)}") from None


class Output:
    """Writes to screen and/or a log file; ``echo`` lines go to the log only (LAMMPS default).

    After :meth:`close` the next line reopens the log (and a screen file) in append mode: a
    Simulation run again after ``close()`` adds to its log, never truncates it."""

    def __init__(self, screen=None, logfile=None, echo: str = "log", unbuffered: bool = False):
        self.screen = screen
        self.log = logfile
        # Where input lines are echoed (LAMMPS's -echo / echo command): none screen log both.
        self.echo_to = echo
        self.unbuffered = unbuffered
        # thermo_modify flush yes: every line reaches the files at once (kill -9 keeps them).
        self.flush_lines = False
        self._screen_file = None
        self.log_path = getattr(logfile, "name", None) if logfile is not None else None
        self._reopen = []  # (attribute, path) closed by close(), reopened on the next write

    _open_output = staticmethod(open_output)

    @classmethod
    def open(cls, screen=True, log_path: str | None = None, protect=(), echo: str = "log",
             unbuffered: bool = False):
        """``screen``: True (the terminal), False/None (nowhere) or a file name (lmp -screen)."""
        logfile = open_output(log_path, "log", protect) if log_path else None
        if isinstance(screen, str) and screen:
            out = cls(open_output(screen, "screen", protect), logfile, echo, unbuffered)
            out._screen_file = out.screen
            return out
        return cls(sys.stdout if screen or screen == "" else None, logfile, echo, unbuffered)

    def open_log(self, path, append=False, protect=()):
        """The ``log`` command: close the current log, open ``path`` (None: no log)."""
        self.close_log()
        self._reopen = [r for r in self._reopen if r[0] != "log"]
        if path is None:
            return
        self.log = open_output(path, "log", protect, "a" if append else "w")
        self.log_path = path

    def close_log(self):
        if self.log is not None:
            log, self.log = self.log, None
            try:
                log.close()
            except OSError as exc:
                raise OutputError(f"cannot write log file {self.log_path}: {os_reason(exc)}") from None

    def _reopen_closed(self):
        for attr, path in self._reopen:
            fp = open_output(path, attr, (), "a")
            setattr(self, attr, fp)
            if attr == "screen":
                self._screen_file = fp
        self._reopen = []

    def _write(self, stream, text, what):
        try:
            stream.write(text)
        except BrokenPipeError:
            raise
        except OSError as exc:
            name = self.log_path if what == "log" else getattr(stream, "name", what)
            raise OutputError(f"cannot write {what} file {name}: {os_reason(exc)}") from None

    def print(self, text: str) -> None:
        if self._reopen:
            self._reopen_closed()
        line = text + "\n"
        with _CRITICAL:  # a signal waits until the row is in both files
            stream, what = self.screen, "screen"
            try:
                if stream is not None:
                    stream.write(line)
                stream, what = self.log, "log"
                if stream is not None:
                    stream.write(line)
            except BrokenPipeError:
                raise
            except OSError as exc:
                name = self.log_path if what == "log" else getattr(stream, "name", what)
                raise OutputError(f"cannot write {what} file {name}: {os_reason(exc)}") from None
            if self.unbuffered or self.flush_lines:
                self.flush()

    def echo(self, text: str) -> None:
        if self._reopen:
            self._reopen_closed()
        if self.log is not None and self.echo_to in ("log", "both"):
            self._write(self.log, text + "\n", "log")
        if self.screen is not None and self.echo_to in ("screen", "both"):
            self._write(self.screen, text + "\n", "screen")

    def error(self, text: str) -> None:
        """The ``ERROR: ...`` line into the log (the command line prints it on the screen);
        a log that cannot take it any more is left as it is."""
        for stream in (self.log, self._screen_file):  # a screen file (lmp -screen F) too
            if stream is not None:
                try:
                    stream.write(f"ERROR: {text}\n")
                    stream.flush()
                except (OSError, ValueError):
                    pass

    def flush(self):
        for s, what in ((self.screen, "screen"), (self.log, "log")):
            if s is not None:
                try:
                    s.flush()
                except BrokenPipeError:
                    raise
                except OSError as exc:
                    name = self.log_path if what == "log" else getattr(s, "name", what)
                    raise OutputError(f"cannot write {what} file {name}: {os_reason(exc)}") from None

    def close(self):
        if self.log is not None:
            if self.log_path:
                self._reopen.append(("log", self.log_path))
            self.close_log()
        if self._screen_file is not None:
            self._reopen.append(("screen", self._screen_file.name))
            fp, self._screen_file, self.screen = self._screen_file, None, None
            fp.close()
