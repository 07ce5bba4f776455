"""Device kernels of fix indent (host version: mdgpu.indentmath.indent_host): indent_force
(sphere, cylinder, plane) and indent_cone_force (the cone's surface distances inlined only
there, so the common kernel compiles as fast as before).

Layout: positions and forces (3, N) in the storage dtype; the indenter parameters a float64
array (mdgpu.indentmath layout); per-atom energy and force on the indenter go to four float64
rows (N columns) summed on the device by rows_partial + group_final, so a step reads nothing
back. Arithmetic in float64 on absolute positions (the stored x plus the single-precision origin,
fix_rows.py gives the precision of that sum; zero origin in double and mixed), as the host
version; the force added is rounded to the storage dtype once.
"""
from __future__ import annotations

from numba import cuda, float64

from ... import indentmath as im
from .fix_rows import origin_args, rows, sum_rows

_CACHE = {}


def _no_cone(p, x0, x1, x2):
    return 0.0, 0.0, 0.0, 0.0


def _device_atom(cone):
    """mdgpu.indentmath.indent_atom with its helpers bound to inline device functions
    (compile_ptx has no GPU context for others); without the cone's unless ``cone``."""
    from .device_calls import _rebind
    env = {}
    for helper in (im._minimum_image,) + (im.CONE_CALLS if cone else ()):
        env[helper.__name__] = cuda.jit(device=True, inline=True)(_rebind(helper, env))
    if not cone:
        env["_cone_atom"] = cuda.jit(device=True, inline=True)(_no_cone)
    return cuda.jit(device=True, inline=True)(_rebind(im.indent_atom, env))


def _make_kernel(S, atom):
    def indent_force(x, f, mask, bit, n, o0, o1, o2, p, rows):
        """f += the indenter force; rows 0..3 = energy and minus the force added."""
        i = cuda.grid(1)
        if i >= n:
            return
        for r in range(4):
            rows[r, i] = 0.0
        if (mask[i] & bit) == 0:
            return
        fx, fy, fz, e = atom(p, float64(x[0, i]) + o0, float64(x[1, i]) + o1, float64(x[2, i]) + o2)
        if e == 0.0 and fx == 0.0 and fy == 0.0 and fz == 0.0:
            return
        f[0, i] += S(fx)
        f[1, i] += S(fy)
        f[2, i] += S(fz)
        rows[0, i] = e
        rows[1, i] = -fx
        rows[2, i] = -fy
        rows[3, i] = -fz
    return indent_force


def make_indent_kernels(prec):
    key = ("indent", prec.mode)
    if key in _CACHE:
        return _CACHE[key]
    out = {"indent_force": _make_kernel(prec.store, _device_atom(False)),
           "indent_cone_force": _make_kernel(prec.store, _device_atom(True))}
    _CACHE[key] = out
    return out


def indent_signatures(S, S1, S2, I1, I2, L1, i64):
    from .groups import cuda_types_f64
    F1, F2 = cuda_types_f64()
    origin = (float64, float64, float64)
    return {name: [(S2, S2, I1, i64, i64, *origin, F1, F2)] for name in ("indent_force", "indent_cone_force")}


class IndentDeviceOps:
    """The CUDABackend's primitive of fix indent (Backend's host version: host_groups.py)."""

    def group_indent(self, state, bit, p, sc, slot):
        from .precision import blocks
        out = rows(self, "_indent_rows", 4)
        cone = getattr(p, "indent_cone", None)  # set by fix indent; else read back once
        if cone is None:
            cone = p.indent_cone = im.parameters_of_cone(p.values())
        kernel = self.k.indent_cone_force if cone else self.k.indent_force
        self._launch(kernel, blocks(self.n), self.x, self.f, self.mask, int(bit), self.n, *origin_args(self),
                     p.data, out)
        sum_rows(self, out, 4, sc, slot)
