"""Launch path of the cuda backend, on the CPU (no GPU, no simulator): a prepared launch's
packed driver arguments equal, byte for byte, what numba-cuda itself passes for the same
arguments (its ``_Kernel._prepare_args`` expansion, stored by cuda.core's ParamHolder, the
object numba's launch hands to the driver), for every kernel signature of every precision.
The launch counts per step are held under the simulator in cuda_sim_launches.py (run by
test_cuda_simulator.py)."""
import ctypes
import os
import types as pytypes

import numpy as np
import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM") == "1":
    pytest.skip("numba's real launch path is not importable under the simulator", allow_module_level=True)

from numba.cuda import types  # noqa: E402

from mdgpu.backends.cuda import kernels, prepared  # noqa: E402
from mdgpu.backends.cuda.precision import PRECISION  # noqa: E402

core = pytest.importorskip("cuda.core")
from cuda.core._kernel_arg_handler import ParamHolder  # noqa: E402
from cuda.core.utils import StridedMemoryView  # noqa: E402
from numba.cuda.dispatcher import _Kernel  # noqa: E402


def example_args(sig, rng):
    """Host arrays and scalars of the signature's types (arrays stand in for device arrays:
    only their pointer, shape and strides reach the buffer)."""
    out = []
    for ty in sig:
        if isinstance(ty, types.Array):
            shape = tuple(int(s) for s in rng.integers(1, 9, ty.ndim))
            out.append(np.zeros(shape, dtype=np.dtype(str(ty.dtype))))
        elif isinstance(ty, types.Integer):
            out.append(int(rng.integers(-2**31, 2**31)) if ty.signed else int(rng.integers(0, 2**31)))
        else:
            out.append(float(rng.normal()) * 10.0 ** int(rng.integers(-5, 5)))
    return out


def numba_params(sig, args):
    """The bytes of each driver parameter as numba's own launch path builds them."""
    stub = pytypes.SimpleNamespace(extensions=[])
    kernelargs, retr = [], []
    for ty, a in zip(sig, args):
        v = StridedMemoryView.from_dlpack(a, stream_ptr=-1) if isinstance(a, np.ndarray) else a
        _Kernel._prepare_args(stub, ty, v, 0, retr, kernelargs)
    holder = ParamHolder(kernelargs)
    ptrs = (ctypes.c_void_p * len(kernelargs)).from_address(holder.ptr)
    return kernelargs, holder, ptrs


@pytest.mark.parametrize("mode", sorted(PRECISION))
def test_packed_buffer_equals_numba_bytes(mode):
    rng = np.random.default_rng(17)
    checked = 0
    for name, sigs in kernels.signatures(PRECISION[mode]).items():
        for sig in sigs:
            args = example_args(sig, rng)
            mine = prepared.ArgBuffer(prepared.pack_params(sig, args))
            kernelargs, holder, ptrs = numba_params(sig, args)
            assert len(mine.params) == len(kernelargs), name
            for i in range(len(kernelargs)):
                n = len(mine.params[i])
                assert mine.param_bytes(i) == ctypes.string_at(ptrs[i], n), (name, i)
                # the void* array points at the packed parameter
                assert ctypes.string_at(mine.pointers[i], n) == mine.param_bytes(i)
            checked += 1
    assert checked > 50


def test_a_changed_argument_changes_the_buffer():
    """The check above can fail: a different scalar or array gives different bytes."""
    sig = kernels.signatures(PRECISION["double"])["final_integrate"][0]
    rng = np.random.default_rng(3)
    args = example_args(sig, rng)
    a = prepared.ArgBuffer(prepared.pack_params(sig, args))
    args2 = list(args)
    args2[-1] = -args[-1]
    b = prepared.ArgBuffer(prepared.pack_params(sig, args2))
    assert a.buffer.raw != b.buffer.raw
    kernelargs, holder, ptrs = numba_params(sig, args)
    last = len(kernelargs) - 1
    assert b.param_bytes(last) != ctypes.string_at(ptrs[last], 8)


def test_cache_keys_floats_by_bits():
    assert prepared._key(0.0) != prepared._key(-0.0)
    assert prepared._key(1) != prepared._key(True)


def test_graph_steps_come_from_the_fixes_segment_ops():
    """Which runs may become graph segments: fixes whose every per-step hook is described by
    segment_ops (nve, setforce); a fix without them (nvt) keeps the run per step."""
    import mdgpu
    from mdgpu.backends.cuda import graphs
    base = ("units lj\nlattice fcc 0.8442\nregion box block 0 2 0 2 0 2\ncreate_box 1 box\n"
            "create_atoms 1 box\nmass 1 1.0\npair_style lj/cut 2.5\npair_coeff 1 1 1.0 1.0 2.5\n")
    sim = mdgpu.Simulation.from_string(base + "fix 1 all nve\nfix 2 all setforce NULL 0.5 NULL\n", backend="cpu")
    assert graphs.step_ops(sim) == (("initial_integrate", "nve_initial", 1, 0, 0.0),
                                    ("post_force", "set_f", 1, 1, 0.5),
                                    ("final_integrate", "nve_final", 1, 0, 0.0))
    sim.close()
    sim = mdgpu.Simulation.from_string(base + "fix 1 all nvt temp 1.0 1.0 0.5\n", backend="cpu")
    assert graphs.step_ops(sim) is None
    sim.close()


def test_unknown_launch_path_is_refused():
    from mdgpu.backends.cuda import CUDABackend
    from mdgpu.errors import MdgpuError
    with pytest.raises(MdgpuError, match="^unknown launch path 'fast'; choose from auto, numba, prepared$"):
        CUDABackend(launch="fast")
