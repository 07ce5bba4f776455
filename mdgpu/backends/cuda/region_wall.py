"""Device kernel of fix wall/region (host version: mdgpu.regionwall.region_wall_host).

Layout: positions and forces (3, N) in the storage dtype; the region/wall parameters a float64
array (mdgpu.regionwall layout); per-atom energy, force on the wall and the outside flag go to
five float64 rows (N columns) summed on the device by rows_partial + group_final, so a step
reads nothing back. Arithmetic in float64; the force added is rounded to the storage dtype once.
"""
from __future__ import annotations

from numba import cuda, float64

from ...regionwall import region_wall_atom
from .fix_rows import need_absolute_positions, rows, sum_rows

_CACHE = {}
NROWS = 5


def make_region_wall_kernels(prec):
    key = ("region_wall", prec.mode)
    if key in _CACHE:
        return _CACHE[key]
    S = prec.store
    from .groups import with_device_calls
    # the helpers it calls are inlined device functions (compile_ptx has no GPU context)
    atom = cuda.jit(device=True, inline=True)(with_device_calls(region_wall_atom))

    def region_wall_force(x, f, mask, bit, n, q, rows):
        """f += the region wall force; rows 0..4 = energy, minus the force added, outside flag."""
        i = cuda.grid(1)
        if i >= n:
            return
        for r in range(NROWS):
            rows[r, i] = 0.0
        if (mask[i] & bit) == 0:
            return
        fx, fy, fz, e, bad = atom(q, float64(x[0, i]), float64(x[1, i]), float64(x[2, i]))
        f[0, i] += S(fx)
        f[1, i] += S(fy)
        f[2, i] += S(fz)
        rows[0, i] = e
        rows[1, i] = -fx
        rows[2, i] = -fy
        rows[3, i] = -fz
        rows[4, i] = bad

    out = {"region_wall_force": region_wall_force}
    _CACHE[key] = out
    return out


def region_wall_signatures(S, S1, S2, I1, I2, L1, i64):
    from .groups import cuda_types_f64
    F1, F2 = cuda_types_f64()
    return {"region_wall_force": [(S2, S2, I1, i64, i64, F1, F2)]}


class RegionWallDeviceOps:
    """The CUDABackend's primitive of fix wall/region (host version: host_groups.py)."""

    def group_region_wall(self, state, bit, q, sc, slot):
        from .precision import blocks
        need_absolute_positions(self, "fix wall/region")
        out = rows(self, "_region_wall_rows", NROWS)
        self._launch(self.k.region_wall_force, blocks(self.n), self.x, self.f, self.mask, int(bit), self.n, q.data,
                     out)
        sum_rows(self, out, NROWS, sc, slot)
