"""A text sink for screen and log: ``print`` goes to both, ``echo`` to the log only."""
from __future__ import annotations

import os
import sys

from .errors import MdgpuError


class Output:
    """Writes to screen and/or a log file; ``echo`` lines go to the log only (LAMMPS default)."""

    def __init__(self, screen=None, logfile=None, echo: str = "log", unbuffered: bool = False):
        self.screen = screen
        self.log = logfile
        # Where input lines are echoed (LAMMPS's -echo / echo command): none screen log both.
        self.echo_to = echo
        self.unbuffered = unbuffered
        self._screen_file = None

    @staticmethod
    def _open_output(path, what, protect):
        for p in protect:
            if os.path.exists(path) and os.path.exists(p) and os.path.samefile(path, p):
                raise MdgpuError(f"{what} file {path} is an input file; refusing to overwrite it")
        try:
            return open(path, "w")
        except OSError as exc:
            raise MdgpuError(f"cannot open {what} file {path}: {exc.strerror}") from None

    @classmethod
    def open(cls, screen=True, log_path: str | None = None, protect=(), echo: str = "log",
             unbuffered: bool = False):
        """``screen``: True (the terminal), False/None (nowhere) or a file name (lmp -screen)."""
        logfile = cls._open_output(log_path, "log", protect) if log_path else None
        if isinstance(screen, str) and screen:
            out = cls(cls._open_output(screen, "screen", protect), logfile, echo, unbuffered)
            out._screen_file = out.screen
            return out
        return cls(sys.stdout if screen or screen == "" else None, logfile, echo, unbuffered)

    def print(self, text: str) -> None:
        if self.screen is not None:
            self.screen.write(text + "\n")
        if self.log is not None:
            self.log.write(text + "\n")
        if self.unbuffered:
            self.flush()

    def echo(self, text: str) -> None:
        if self.log is not None and self.echo_to in ("log", "both"):
            self.log.write(text + "\n")
        if self.screen is not None and self.echo_to in ("screen", "both"):
            self.screen.write(text + "\n")

    def flush(self):
        for s in (self.screen, self.log):
            if s is not None:
                s.flush()

    def close(self):
        if self.log is not None:
            self.log.close()
            self.log = None
        if self._screen_file is not None:
            self._screen_file.close()
            self._screen_file = self.screen = None
