"""SIGINT, SIGTERM and SIGHUP during a run: stop at once, but never inside an output record.

The command line installs the handlers (:func:`install`). A signal that arrives while a thermo
row or a dump frame is being written is held until that record is complete
(:func:`critical`), so the files the run leaves end on whole rows and whole frames; outside a
record it raises at once: :class:`Interrupted` (a KeyboardInterrupt) for SIGINT,
:class:`Terminated` for SIGTERM and SIGHUP. The script runner adds where and at which step,
closes every output and the command line exits 130, 143 or 129 (128 + signal number).
"""
from __future__ import annotations

import signal
import threading

NAMES = {signal.SIGINT: "SIGINT", signal.SIGTERM: "SIGTERM", signal.SIGHUP: "SIGHUP"}


class Stop:
    """Mixin: ``signum``, ``message`` (the ERROR text, set by the runner), ``exit_code``."""

    def _init(self, signum, message=None):
        self.signum = signum
        self.message = message or f"mdgpu: {self.verb} by {NAMES.get(signum, signum)}"
        self.exit_code = 128 + int(signum)

    @property
    def verb(self):
        return "interrupted" if self.signum == signal.SIGINT else "terminated"

    def __str__(self):
        return self.message


class Interrupted(Stop, KeyboardInterrupt):
    """SIGINT (Ctrl-C), still a KeyboardInterrupt for code that catches that."""

    def __init__(self, signum=signal.SIGINT, message=None):
        KeyboardInterrupt.__init__(self)
        self._init(signum, message)


class Terminated(Stop, BaseException):
    """SIGTERM or SIGHUP: not an Exception, so no ``except Exception`` swallows it."""

    def __init__(self, signum, message=None):
        BaseException.__init__(self)
        self._init(signum, message)


class _Local(threading.local):
    depth = 0        # nesting of critical blocks in this thread
    pending = None   # a signal held until the outermost block ends


_state = _Local()


class _Critical:
    """A class, not a generator context manager: this is entered for every output line."""

    __slots__ = ()

    def __enter__(self):
        _state.depth += 1

    def __exit__(self, *exc):
        st = _state
        st.depth -= 1
        if st.depth == 0 and st.pending is not None:
            signum, st.pending = st.pending, None
            raise _stop(signum)
        return False


_CRITICAL = _Critical()


def critical():
    """Hold SIGINT/SIGTERM/SIGHUP until the block (one output record) is written."""
    return _CRITICAL


def _depth():
    return _state.depth


def _stop(signum):
    return Interrupted(signum) if signum == signal.SIGINT else Terminated(signum)


def _handler(signum, frame):
    if _depth() > 0:
        _state.pending = signum
        return
    raise _stop(signum)


def install():
    """Install the handlers (main thread only; the command line calls this). Returns what
    :func:`restore` needs to put the previous handlers back."""
    if threading.current_thread() is not threading.main_thread():
        return None
    return {sig: signal.signal(sig, _handler) for sig in NAMES}


def restore(previous):
    if previous:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
