"""Parameter records: the sizes and cell grid a kernel family reads, in one small int64
device array instead of a dozen scalar arguments per launch (numba types, converts and packs
each argument on every call; the driver copies each into the launch's parameter space).

The geometry record ``geom`` (int64, NGEOM slots) serves the pair kernels and the list
build: atom count, list stride, image bits, cells per side, stencil reach, periodic flags and
the largest image shift. It is uploaded when a value changes (a list growth changes the
stride; a re-grid the cells), which the backend checks on the host before each launch that
reads it: a tuple comparison, no device traffic on the steps where nothing changed.
"""
import numpy as np
from numba import cuda

N, STRIDE, BITS, NCX, NCY, NCZ, RX, RY, RZ, PX, PY, PZ, SMAX = range(13)
NGEOM = 16


class GeomRecord:
    """Host mirror and device copy of the geometry record."""

    def __init__(self):
        self.values = None
        self.data = cuda.to_device(np.zeros(NGEOM, dtype=np.int64))

    def get(self, n, stride, bits, grid9, smax):
        """The device record for these values (uploaded only when they changed)."""
        values = (int(n), int(stride), int(bits), *grid9, int(smax))
        if values != self.values:
            host = np.zeros(NGEOM, dtype=np.int64)
            host[:len(values)] = values
            self.data.copy_to_device(host)
            self.values = values
        return self.data
