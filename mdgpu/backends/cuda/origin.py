"""The single-precision position origin of the cuda backend.

In single precision the device holds positions, box bounds and the shrink-wrap minima as
float32 numbers relative to ``origin`` (float64, the box's lower corner at set-up:
``backends.base.position_origin``), so their spacing follows the box's size, not its offset.
The kernels are translation-invariant in that frame; only values that cross the device
boundary in absolute coordinates move between frames: host uploads and downloads (backend.py)
and the fixes' float64 scalars that hold positions (a centre of mass, a fixed point), which the
one-thread kernel here shifts on the device. In double and mixed the origin is zero and none
of this runs. Layout: ``sc`` a fix's float64 scalars; ``w`` float64 scalars of a weight.
"""
import functools

from numba import cuda


def _shift3(sc, slot, ox, oy, oz, w, wslot):
    """sc[slot + d] += o_d * w[wslot] (w[wslot] = 1 for a point, the group mass for m x)."""
    if cuda.grid(1) != 0:
        return
    s = w[wslot]
    sc[slot] += ox * s
    sc[slot + 1] += oy * s
    sc[slot + 2] += oz * s


@functools.lru_cache(None)
def shift3_kernel():
    """The jitted kernel (compiled on first use: only single-precision runs with position
    scalars need it)."""
    return cuda.jit(_shift3)
