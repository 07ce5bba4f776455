"""Parameter records: the sizes and cell grid a kernel family reads, in one small int64
device array instead of a dozen scalar arguments per launch (numba types, converts and packs
each argument on every call; the driver copies each into the launch's parameter space).

The geometry record ``geom`` (int64, NGEOM slots) serves the wrap / cell index, the list
build and the pair kernels: atom count, list stride, image bits, cells per side, stencil
reach, periodic flags, the largest image shift and the cell capacity per side.

Who writes which slot: the host writes N, STRIDE, BITS, PX..PZ, SMAX, CAPX..CAPZ (they
change at a list growth or a host re-grid only, both at host syncs). The cells per side and
the reach (NCX..NCZ, RX..RZ) are the host's too on a box that does not change; on a changing
box (``device_cells``) the device owns them: regrid.regrid_cells rewrites them at every list
build from the device box, so a host upload must not overwrite them with its older mirror.
Uploads happen when a host value changed, which the backend checks on the host before each
launch that reads the record: a tuple comparison, no device traffic on the steps where
nothing changed.
"""
import numpy as np
from numba import cuda

N, STRIDE, BITS, NCX, NCY, NCZ, RX, RY, RZ, PX, PY, PZ, SMAX, CAPX, CAPY, CAPZ = range(16)
NGEOM = 16


class GeomRecord:
    """Host mirror and device copy of the geometry record. ``device_cells``: the device owns
    NCX..RZ after the first upload (or after ``reset``)."""

    def __init__(self, device_cells=False):
        self.device_cells = bool(device_cells)
        self.values = None
        self.data = cuda.to_device(np.zeros(NGEOM, dtype=np.int64))

    def reset(self):
        """The host made a new grid: the next ``get`` uploads all of the record."""
        self.values = None

    def get(self, n, stride, bits, grid9, smax, cap=None):
        """The device record for these values (uploaded only when they changed). ``grid9``:
        (ncx ncy ncz rx ry rz px py pz); ``cap`` the cells per side the cell arrays hold
        (default ncx ncy ncz)."""
        grid9 = tuple(int(v) for v in grid9)
        cap = grid9[:3] if cap is None else tuple(int(v) for v in cap)
        host = (int(n), int(stride), int(bits), *grid9[6:9], int(smax), *cap)
        values = host if self.device_cells else host + grid9[:6]
        if values == self.values:
            return self.data
        rec = np.zeros(NGEOM, dtype=np.int64)
        rec[N:BITS + 1] = host[:3]
        rec[NCX:RZ + 1] = grid9[:6]
        rec[PX:CAPZ + 1] = host[3:]
        if self.values is None or not self.device_cells:
            self.data.copy_to_device(rec)
        else:  # the host's slots only: the device's cells and reach stay
            self.data[N:BITS + 1].copy_to_device(rec[N:BITS + 1])
            self.data[PX:CAPZ + 1].copy_to_device(rec[PX:CAPZ + 1])
        self.values = values
        return self.data
