"""Device kernels of fix wall/region (host version: mdgpu.regionwall.region_wall_host), one a
region shape (region_wall_block, _sphere, _cylinder, _prism, _plane, _cone): each inlines only its shape's
surface functions, which keeps the compile of each small (all of them in one kernel, every
inlined helper copied at each use, took minutes).

Layout: positions and forces (3, N) in the storage dtype; the region/wall parameters a float64
array (mdgpu.regionwall layout); per-atom energy, force on the wall and the outside flag go to
five float64 rows (N columns) summed on the device (fix_rows), so a step reads nothing back.
Arithmetic in float64 on absolute positions (the stored x plus the single-precision origin,
fix_rows.py gives the precision of that sum; zero origin in double and mixed), as the host
version; the force added is rounded to the storage dtype once.
"""
from __future__ import annotations

from numba import cuda, float64

from ... import regionwall as rw
from .fix_rows import origin_args, rows, sum_rows

_CACHE = {}
NROWS = 5
SHAPES = {rw.BLOCK: "block", rw.SPHERE: "sphere", rw.CYLINDER: "cylinder", rw.PRISM: "prism", rw.PLANE: "plane",
          rw.CONE: "cone"}


def _device_atom(shape):
    """mdgpu.regionwall.region_wall_atom with its helpers and one shape's (match, face,
    nearest) bound to inline device functions (compile_ptx has no GPU context for others)."""
    from .device_calls import _rebind
    env = {}
    match, face, nearest = rw.SHAPE_PARTS[shape]
    for helper in rw.HELPERS + (match, face, nearest):
        env[helper.__name__] = cuda.jit(device=True, inline=True)(_rebind(helper, env))
    env["_match"], env["_face"], env["_nearest"] = (env[fn.__name__] for fn in (match, face, nearest))
    env["_ncontacts"] = cuda.jit(device=True, inline=True)(rw._ncontacts)
    return cuda.jit(device=True, inline=True)(_rebind(rw.region_wall_atom, env))


def _make_kernel(S, atom):
    def region_wall_force(x, f, mask, bit, n, o0, o1, o2, q, rows):
        """f += the region wall force; rows 0..4 = energy, minus the force added, outside flag."""
        i = cuda.grid(1)
        if i >= n:
            return
        for r in range(NROWS):
            rows[r, i] = 0.0
        if (mask[i] & bit) == 0:
            return
        fx, fy, fz, e, bad = atom(q, float64(x[0, i]) + o0, float64(x[1, i]) + o1, float64(x[2, i]) + o2)
        f[0, i] += S(fx)
        f[1, i] += S(fy)
        f[2, i] += S(fz)
        rows[0, i] = e
        rows[1, i] = -fx
        rows[2, i] = -fy
        rows[3, i] = -fz
        rows[4, i] = bad
    return region_wall_force


def make_region_wall_kernels(prec):
    key = ("region_wall", prec.mode)
    if key in _CACHE:
        return _CACHE[key]
    out = {f"region_wall_{name}": _make_kernel(prec.store, _device_atom(shape)) for shape, name in SHAPES.items()}
    _CACHE[key] = out
    return out


def region_wall_signatures(S, S1, S2, I1, I2, L1, i64):
    from .groups import cuda_types_f64
    F1, F2 = cuda_types_f64()
    origin = (float64, float64, float64)
    return {f"region_wall_{name}": [(S2, S2, I1, i64, i64, *origin, F1, F2)] for name in SHAPES.values()}


class RegionWallDeviceOps:
    """The CUDABackend's primitive of fix wall/region (host version: host_groups.py)."""

    def group_region_wall(self, state, bit, q, sc, slot):
        from .precision import blocks
        out = rows(self, "_region_wall_rows", NROWS)
        shape = getattr(q, "region_shape", None)
        if shape is None:  # read back once per parameter array (a fix builds it at set-up)
            shape = q.region_shape = SHAPES[int(q.values()[rw.SHAPE])]
        kernel = getattr(self.k, "region_wall_" + shape)
        self._launch(kernel, blocks(self.n), self.x, self.f, self.mask, int(bit), self.n, *origin_args(self),
                     q.data, out)
        sum_rows(self, out, NROWS, sc, slot)
