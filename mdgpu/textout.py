"""A text sink for screen and log: ``print`` goes to both, ``echo`` to the log only."""
from __future__ import annotations

import os
import sys

from .errors import MdgpuError


class Output:
    """Writes to screen and/or a log file; ``echo`` lines go to the log only (LAMMPS default)."""

    def __init__(self, screen=None, logfile=None):
        self.screen = screen
        self.log = logfile

    @classmethod
    def open(cls, screen: bool = True, log_path: str | None = None, protect=()):
        logfile = None
        if log_path:
            for p in protect:
                if os.path.exists(log_path) and os.path.exists(p) and os.path.samefile(log_path, p):
                    raise MdgpuError(f"log file {log_path} is an input file; refusing to overwrite it")
            try:
                logfile = open(log_path, "w")
            except OSError as exc:
                raise MdgpuError(f"cannot open log file {log_path}: {exc.strerror}") from None
        return cls(sys.stdout if screen else None, logfile)

    def print(self, text: str) -> None:
        if self.screen is not None:
            self.screen.write(text + "\n")
        if self.log is not None:
            self.log.write(text + "\n")

    def echo(self, text: str) -> None:
        if self.log is not None:
            self.log.write(text + "\n")

    def flush(self):
        for s in (self.screen, self.log):
            if s is not None:
                s.flush()

    def close(self):
        if self.log is not None:
            self.log.close()
            self.log = None
