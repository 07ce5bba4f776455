"""Prepared launches: a kernel's driver argument buffer packed once per (kernel, arguments),
then launched through the CUDA driver API (``cuda.bindings.driver.cuLaunchKernel``) with no
per-call typing or packing (numba's dispatcher types, converts and packs every argument on
every call: about 3.5 us per array argument).

Buffer layout, as numba-cuda's ``_Kernel._prepare_args`` expands the arguments and
``cuda.core``'s ParamHolder stores them: an array of ndim d is 5 + 2 d parameters, each an
8-byte integer (meminfo 0, parent 0, size, itemsize, data pointer, shape, strides in bytes);
an integer scalar its own width; float64 8 bytes; float32 4 bytes. Parameters are laid out
one after another, each at an offset that is a multiple of its size, and ``kernelParams``
(void **) points at each. ``tests/test_cuda_launches.py`` checks, on the CPU, that these
bytes equal numba's own for the same arguments.

The numba path stays the fallback (and the only path under the CUDA simulator): ``enabled()``
says whether the driver API is usable here.
"""
from __future__ import annotations

import ctypes
import struct

import numpy as np

from .precision import BLOCK

_INT = {8: "b", 16: "h", 32: "i", 64: "q"}


def array_fields(a):
    """(size, itemsize, data pointer, shape, strides in bytes) of a device array (numba's
    DeviceNDArray or anything with ``__cuda_array_interface__``), a cuda.core
    StridedMemoryView or a host numpy array (the CPU tests)."""
    if isinstance(a, np.ndarray):
        return a.size, a.itemsize, a.ctypes.data, tuple(a.shape), tuple(a.strides)
    cai = getattr(a, "__cuda_array_interface__", None)
    if cai is not None:
        dt = np.dtype(cai["typestr"])
        shape = tuple(int(s) for s in cai["shape"])
        strides = cai.get("strides")
        if strides is None:  # C order
            strides, acc = [], dt.itemsize
            for s in reversed(shape):
                strides.append(acc)
                acc *= s
            strides = tuple(reversed(strides))
        return int(np.prod(shape, dtype=np.int64)), dt.itemsize, int(cai["data"][0] or 0), shape, tuple(strides)
    # cuda.core StridedMemoryView
    strides = a._layout.strides_in_bytes or tuple(np.empty(a.shape, dtype=a.dtype).strides)
    return a.size, a.dtype.itemsize, a.ptr, tuple(a.shape), tuple(strides)


def pack_params(argtypes, args):
    """Driver parameters of one launch: a list of bytes objects, one per parameter, as numba
    would pass them for ``argtypes`` (numba types) and ``args``."""
    from numba.cuda import types
    out = []
    for ty, val in zip(argtypes, args):
        if isinstance(ty, types.Array):
            size, itemsize, ptr, shape, strides = array_fields(val)
            out.extend(struct.pack("<q", int(v)) for v in (0, 0, size, itemsize, ptr, *shape, *strides))
        elif isinstance(ty, types.Integer):
            code = _INT[ty.bitwidth]
            out.append(struct.pack("<" + (code if ty.signed else code.upper()), int(val)))
        elif ty == types.float64:
            out.append(struct.pack("<d", float(val)))
        elif ty == types.float32:
            out.append(struct.pack("<f", float(val)))
        else:
            raise NotImplementedError(f"no prepared launch for an argument of type {ty}")
    return out


class ArgBuffer:
    """The packed parameters and the void* array pointing at each (kept alive together)."""

    def __init__(self, params):
        offsets, off = [], 0
        for p in params:
            off = (off + len(p) - 1) // len(p) * len(p)
            offsets.append(off)
            off += len(p)
        self.params = params
        self.buffer = ctypes.create_string_buffer(max(off, 8))
        for p, o in zip(params, offsets):
            ctypes.memmove(ctypes.addressof(self.buffer) + o, p, len(p))
        base = ctypes.addressof(self.buffer)
        self.pointers = (ctypes.c_void_p * max(1, len(params)))(*[base + o for o in offsets])
        self.offsets = offsets

    @property
    def address(self) -> int:
        return ctypes.addressof(self.pointers)

    def param_bytes(self, i) -> bytes:
        return self.buffer.raw[self.offsets[i]:self.offsets[i] + len(self.params[i])]


class PreparedLaunch:
    """One (kernel, grid, arguments): compiled, typed and packed at construction; ``launch()``
    is one driver call. Holds the argument objects, so their device memory outlives it."""

    def __init__(self, dispatcher, nblocks, args, stream=0):
        argtypes = tuple(dispatcher.typeof_pyval(a) for a in args)
        kernel = dispatcher.compile(argtypes)
        self.args = args
        self.nblocks = int(nblocks)
        self.buf = ArgBuffer(pack_params(kernel.argument_types, args))
        self.handle = function_handle(kernel._codelibrary.get_cufunc().handle)
        self.stream = stream
        self.name = dispatcher.py_func.__name__

    def launch(self):
        from cuda.bindings import driver
        err, = driver.cuLaunchKernel(self.handle, self.nblocks, 1, 1, BLOCK, 1, 1, 0, self.stream,
                                     self.buf.address, 0)
        if err != driver.CUresult.CUDA_SUCCESS:
            raise RuntimeError(f"cuLaunchKernel({self.name}) failed: {err}")


def function_handle(handle):
    """A CUfunction for the driver calls from numba's handle (cuda.core gives a CUkernel of a
    library in newer releases: its function in the current context)."""
    from cuda.bindings import driver
    if isinstance(handle, driver.CUkernel):
        err, fn = driver.cuKernelGetFunction(handle)
        if err != driver.CUresult.CUDA_SUCCESS:
            raise RuntimeError(f"cuKernelGetFunction failed: {err}")
        return fn
    if isinstance(handle, driver.CUfunction):
        return handle
    return driver.CUfunction(int(handle))


def _key(a):
    if isinstance(a, (float, np.floating)):
        return float.hex(float(a))  # by bits: 0.0 and -0.0 are different arguments
    if isinstance(a, (int, np.integer)):
        return (type(a), a)
    return id(a)


class PreparedLaunches:
    """Cache of prepared launches keyed by (kernel, grid, arguments): scalars by value, arrays
    by identity (the cache holds them, so an id is never reused while its entry lives)."""

    LIMIT = 2048  # views made per call (ctl slices) would otherwise grow the cache without end

    def __init__(self, stream=0):
        self.cache = {}
        self.stream = stream
        self.packs = 0

    def get(self, dispatcher, nblocks, args):
        """The prepared launch of these arguments (packed on first use)."""
        key = (id(dispatcher), nblocks, *map(_key, args))
        pl = self.cache.get(key)
        if pl is None:
            if len(self.cache) >= self.LIMIT:
                self.cache.clear()
            pl = self.cache[key] = PreparedLaunch(dispatcher, nblocks, args, self.stream)
            self.packs += 1
        return pl

    def launch(self, dispatcher, nblocks, args):
        self.get(dispatcher, nblocks, args).launch()


def enabled() -> bool:
    """Whether prepared launches can run here: a real GPU and the driver bindings (never under
    the CUDA simulator)."""
    from numba import config
    if config.ENABLE_CUDASIM:
        return False
    try:
        from cuda.bindings import driver  # noqa: F401
        from numba import cuda
        return bool(cuda.is_available())
    except Exception:
        return False
