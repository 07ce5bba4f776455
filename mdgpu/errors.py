"""User-facing errors. The CLI prints them as one line and exits with status 1."""


class MdgpuError(Exception):
    """An error caused by the user's input or request, never by a bug in mdgpu."""


class InputError(MdgpuError):
    """An error located in an input script: ``FILE:LINE: COMMAND: reason``."""

    def __init__(self, file: str, line: int, command: str, reason: str):
        self.file, self.line, self.command, self.reason = file, line, command, reason
        super().__init__(f"{file}:{line}: {command}: {reason}")


def located(file: str, line: int, command: str, exc: MdgpuError) -> InputError:
    """``exc`` located in a script: an InputError that is still of ``exc``'s kind, so
    ``except OutputError`` (or PhysicsError, NotSupportedError) catches it from a script too."""
    kind = type(exc)
    if kind is MdgpuError or issubclass(kind, InputError):
        return InputError(file, line, command, str(exc))
    return _located_class(kind)(file, line, command, str(exc))


_LOCATED = {}


def _located_class(kind):
    if kind not in _LOCATED:
        _LOCATED[kind] = type(kind.__name__, (InputError, kind), {"__module__": __name__})
    return _LOCATED[kind]


class NotSupportedError(MdgpuError):
    """A LAMMPS feature that mdgpu knows by name but does not model."""


def optional_import(module: str, extra: str, feature: str):
    """Import an optional dependency, or a one-line error naming the extra that installs it."""
    import importlib
    try:
        return importlib.import_module(module)
    except ImportError:
        raise MdgpuError(f"{feature} needs {module.split('.')[0]}, which is not installed: "
                         f"pip install 'mdgpu[{extra}]'") from None


class PhysicsError(MdgpuError):
    """The system itself failed: a blow-up, overlapping atoms, lost atoms."""


class OutputError(MdgpuError):
    """An output could not be opened or written (refused overwrite, disk full, I/O error)."""


def os_reason(exc: OSError) -> str:
    """The one-line reason of an OSError, in the system's words (``No space left on device``)."""
    return exc.strerror or type(exc).__name__


def read_text(path: str, what: str) -> str:
    """The text of an input file (script, include, data file), or a one-line MdgpuError.

    Binary files (a NUL byte) are refused; text that is not UTF-8 is read as Latin-1, so a
    stray accented character in a comment does not stop a script LAMMPS would run."""
    try:
        with open(path, "rb") as fh:
            data = fh.read()
    except OSError as exc:
        raise MdgpuError(f"cannot open {what} {path}: {os_reason(exc)}") from None
    if b"\0" in data:
        raise MdgpuError(f"cannot read {what} {path}: it is a binary file, not text")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return data.decode("latin-1")


# The command line sets this: unexpected exceptions then leave their traceback in a file.
CRASH_REPORTS = False


def crash_report(exc: BaseException) -> str | None:
    """Write ``exc``'s traceback to mdgpu-crash-PID.txt (the working directory, else the
    temporary directory) once; returns the file's path (None when nothing could be written)."""
    import os
    import tempfile
    import traceback
    done = getattr(exc, "_mdgpu_crash_file", None)
    if done is not None:
        return done
    text = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
    name = f"mdgpu-crash-{os.getpid()}.txt"
    for folder in (os.getcwd(), tempfile.gettempdir()):
        path = os.path.join(folder, name)
        try:
            with open(path, "w") as fh:
                fh.write(text)
        except OSError:
            continue
        try:
            exc._mdgpu_crash_file = path
        except AttributeError:
            pass
        return path
    return None


def internal_error_line(exc: BaseException) -> str:
    """``internal error (KeyError: 'x'); please report it with FILE`` (the crash file)."""
    path = crash_report(exc)
    msg = str(exc).splitlines()[0] if str(exc) else ""
    where = f"; please report it with {path}" if path else "; please report it"
    return f"internal error ({type(exc).__name__}: {msg}){where}"
