"""User-facing errors. The CLI prints them as one line and exits with status 1."""


class MdgpuError(Exception):
    """An error caused by the user's input or request, never by a bug in mdgpu."""


class InputError(MdgpuError):
    """An error located in an input script: ``FILE:LINE: COMMAND: reason``."""

    def __init__(self, file: str, line: int, command: str, reason: str):
        self.file, self.line, self.command, self.reason = file, line, command, reason
        super().__init__(f"{file}:{line}: {command}: {reason}")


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
