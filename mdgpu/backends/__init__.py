"""Backends behind one interface (:class:`Backend`): reference (numpy), cpu (numba), cuda."""
from __future__ import annotations

import os

from ..errors import MdgpuError
from .base import Backend, ForceResult, PRECISIONS

BACKENDS = ("auto", "reference", "cpu", "cuda")


def cuda_available() -> bool:
    """True when numba.cuda sees a usable GPU (never true under the simulator)."""
    if os.environ.get("NUMBA_ENABLE_CUDASIM") == "1":
        return False
    try:
        from numba import cuda
        return bool(cuda.is_available())
    except Exception:  # no driver, no toolkit: simply no GPU
        return False


def make_backend(name: str = "auto", precision: str = "double", threads: int | None = None) -> Backend:
    """Create a backend by name; ``auto`` picks cuda where a GPU is usable, else cpu."""
    if name not in BACKENDS:
        raise MdgpuError(f"unknown backend {name!r}; choose from {', '.join(BACKENDS)}")
    if precision not in PRECISIONS:
        raise MdgpuError(f"unknown precision {precision!r}; choose from {', '.join(PRECISIONS)}")
    if name == "auto":
        name = "cuda" if cuda_available() else "cpu"
    if name == "reference":
        from .reference import ReferenceBackend
        if precision != "double":
            raise MdgpuError("the reference backend computes in double precision only")
        return ReferenceBackend(precision, threads)
    if threads is not None:
        if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
            raise MdgpuError(f"threads must be a positive integer, got {threads!r}")
        if name in ("cpu", "reference"):
            import numba
            most = numba.config.NUMBA_NUM_THREADS
            if threads > most:
                raise MdgpuError(f"{threads} threads asked for, but numba allows at most {most} here "
                                 "(the cores it found, or NUMBA_NUM_THREADS)")
    if name == "cpu":
        from .cpu import CPUBackend
        return CPUBackend(precision, threads)
    import importlib.util
    if importlib.util.find_spec("numba_cuda") is None:
        raise MdgpuError("backend cuda needs numba-cuda, which is not installed: pip install 'mdgpu[cuda]'")
    if os.environ.get("NUMBA_ENABLE_CUDASIM") != "1" and not cuda_available():
        raise MdgpuError("backend cuda: no usable GPU here (numba.cuda found no CUDA driver or device); "
                         "use the cpu backend")
    from .cuda import CUDABackend
    return CUDABackend(precision, threads)


__all__ = ["Backend", "ForceResult", "make_backend", "cuda_available", "BACKENDS", "PRECISIONS"]
