"""Access to the reference engine, the PyPI ``lammps`` module.

The wheel's ``liblammps.so`` needs ``libmpi.so.12``, which ``lammps[mpi]`` installs into the
environment's ``lib/`` - a directory the dynamic loader does not search. Loading it first
by absolute path (RTLD_GLOBAL) lets ``liblammps.so`` resolve it, with no LD_LIBRARY_PATH.
"""
from __future__ import annotations

import ctypes
import glob
import os
import sys

from .errors import MdgpuError

_loaded = False


def _preload_mpi() -> None:
    global _loaded
    if _loaded:
        return
    candidates = []
    for prefix in dict.fromkeys([sys.prefix, sys.exec_prefix, sys.base_prefix]):
        candidates += sorted(glob.glob(os.path.join(prefix, "lib", "libmpi.so.12*")))
    for path in candidates:
        try:
            ctypes.CDLL(path, mode=ctypes.RTLD_GLOBAL)
            _loaded = True
            return
        except OSError:
            continue
    _loaded = True  # a system MPI may still satisfy the loader


def import_lammps():
    """Return the ``lammps`` module, ready to create instances."""
    _preload_mpi()
    try:
        import lammps
    except ImportError as exc:
        raise MdgpuError(f"running LAMMPS needs the lammps Python module, which is not installed ({exc}): "
                         "pip install 'mdgpu[lammps]'") from None
    return lammps


def new_lammps(screen: bool = False, log: str | None = None, extra=()):
    """A fresh LAMMPS instance (quiet by default)."""
    lammps = import_lammps()
    args = ["-nocite", "-log", log or "none"]
    if not screen:
        args += ["-screen", "none"]
    args += list(extra)
    try:
        return lammps.lammps(cmdargs=args)
    except OSError as exc:
        raise MdgpuError(f"cannot load the LAMMPS library: {exc}") from None
