"""Group primitives on the device (fixes and computes; Backend.group_* documents them).

Layout as ``precision.py``: x, v, f (3, N); mask (N,) int32; ids (N,) int64; ``sc`` a
float64 scalar array owned by a fix; ``partial`` (GROUP_ROWS, REDUCE_BLOCKS) float64.
Precision: group sums accumulate in float64 (they feed float64 scalar programs, e.g. the
Nose-Hoover chain) in a fixed order (grid-stride slices, then a shared-memory tree, then one
block over the partials: same input, same bits); per-atom updates run in the storage dtype
with the factor read from ``sc`` and rounded to it. Nothing here reads back to the host.
"""
import functools

import numpy as np
from numba import cuda, float64

from ...random_mars import ranmars_fill
from .device_calls import with_device_calls
from .precision import BLOCK

GROUP_ROWS = 6
# quantity codes of group_partial, with the number of values each sums
Q_COUNT, Q_MASS, Q_MVV, Q_MV, Q_MX, Q_ANGMOM, Q_INERTIA, Q_SUM, Q_KE, Q_MVV6 = range(10)
# Q_SUM sums the vector passed as ``v`` unweighted: the backend passes f for quantity "f".
QUANTITY = {"count": (Q_COUNT, 1), "mass": (Q_MASS, 1), "mvv": (Q_MVV, 1), "mv": (Q_MV, 3), "mx": (Q_MX, 3),
            "angmom": (Q_ANGMOM, 3), "inertia": (Q_INERTIA, 6), "f": (Q_SUM, 3),
            "ke_tensor": (Q_KE, 6), "mvv6": (Q_MVV6, 6)}
_CACHE = {}


def _tree(sh, t, nrows):
    h = BLOCK // 2
    while h > 0:
        cuda.syncthreads()
        if t < h:
            for r in range(nrows):
                sh[r, t] += sh[r, t + h]
        h //= 2


def unwrap(x, image, h, tri, i):
    """The unwrapped position of atom i in the device frame, float64: LAMMPS's unmap
    x + h0 ix + h5 iy + h4 iz, y + h1 iy + h3 iz, z + h2 iz (State.unwrapped's order) with h
    (lx ly lz yz xz xy) when ``tri``, else x + L ix ... with h = L (3,). The box is the
    device's, in the storage dtype: the same lengths the wrap kernels shift positions by, so
    in single precision the unwrap undoes the device's own wraps. Absolute positions are this
    plus the origin (origin.py)."""
    i0, i1, i2 = float64(image[0, i]), float64(image[1, i]), float64(image[2, i])
    ux = float64(x[0, i]) + float64(h[0]) * i0
    uy = float64(x[1, i]) + float64(h[1]) * i1
    uz = float64(x[2, i]) + float64(h[2]) * i2
    if tri:
        ux = ux + float64(h[5]) * i1 + float64(h[4]) * i2
        uy = uy + float64(h[3]) * i2
    return ux, uy, uz


def moment(q, acc, m, ux, uy, uz, vx, vy, vz, cx, cy, cz):
    """acc += one atom's m x (Q_MX), angular momentum or inertia tensor (Q_ANGMOM, Q_INERTIA)
    about (cx, cy, cz), all float64, from its unwrapped position (ux, uy, uz)."""
    if q == Q_MX:
        acc[0] += m * ux
        acc[1] += m * uy
        acc[2] += m * uz
        return
    dx, dy, dz = ux - cx, uy - cy, uz - cz
    if q == Q_ANGMOM:
        acc[0] += m * (dy * vz - dz * vy)
        acc[1] += m * (dz * vx - dx * vz)
        acc[2] += m * (dx * vy - dy * vx)
    else:
        acc[0] += m * (dy * dy + dz * dz)
        acc[1] += m * (dx * dx + dz * dz)
        acc[2] += m * (dx * dx + dy * dy)
        acc[3] -= m * dx * dy
        acc[4] -= m * dy * dz
        acc[5] -= m * dx * dz


_unwrap_dev = cuda.jit(device=True, inline=True)(unwrap)
_moment_dev = cuda.jit(device=True, inline=True)(moment)
_tree_dev = cuda.jit(device=True, inline=True)(_tree)


def make_partial(tri):
    """group_partial with the orthogonal (h = L) or triclinic (h the 6 box values) unmap."""

    def group_partial(q, nrows, x, v, image, h, types, mass, mask, bit, n, sc, center, partial):
        """Block sums of one group quantity (q: Q_*) into partial[0:nrows, block]."""
        sh = cuda.shared.array((GROUP_ROWS, BLOCK), float64)
        acc = cuda.local.array(GROUP_ROWS, float64)
        t = cuda.threadIdx.x
        for r in range(GROUP_ROWS):
            acc[r] = 0.0
        cx = cy = cz = 0.0
        if center >= 0:
            cx, cy, cz = sc[center], sc[center + 1], sc[center + 2]
        for i in range(cuda.blockIdx.x * BLOCK + t, n, cuda.gridDim.x * BLOCK):
            if (mask[i] & bit) == 0:
                continue
            m = float64(mass[types[i]])
            vx, vy, vz = float64(v[0, i]), float64(v[1, i]), float64(v[2, i])
            if q == Q_COUNT:
                acc[0] += 1.0
            elif q == Q_MASS:
                acc[0] += m
            elif q == Q_MVV:
                acc[0] += m * (vx * vx + vy * vy + vz * vz)
            elif q == Q_MV:
                acc[0] += m * vx
                acc[1] += m * vy
                acc[2] += m * vz
            elif q == Q_MVV6:
                acc[0] += m * vx * vx
                acc[1] += m * vy * vy
                acc[2] += m * vz * vz
                acc[3] += m * vx * vy
                acc[4] += m * vx * vz
                acc[5] += m * vy * vz
            elif q == Q_KE:
                # the KE tensor about the velocity at ``center`` (0 when none)
                dx, dy, dz = vx - cx, vy - cy, vz - cz
                acc[0] += m * dx * dx
                acc[1] += m * dy * dy
                acc[2] += m * dz * dz
                acc[3] += m * dx * dy
                acc[4] += m * dx * dz
                acc[5] += m * dy * dz
            elif q == Q_SUM:
                acc[0] += vx
                acc[1] += vy
                acc[2] += vz
            else:
                ux, uy, uz = _unwrap_dev(x, image, h, tri, i)
                _moment_dev(q, acc, m, ux, uy, uz, vx, vy, vz, cx, cy, cz)
        for r in range(GROUP_ROWS):
            sh[r, t] = acc[r]
        _tree_dev(sh, t, nrows)
        if t == 0:
            for r in range(nrows):
                partial[r, cuda.blockIdx.x] = sh[r, 0]
    return group_partial


def make_remove_rotation(S, tri):
    """fix momentum's rotation removal in the storage dtype S with the orthogonal (h = L) or
    triclinic (h the 6 box values) unmap, in unwrap's order of operations."""

    def group_remove_rotation(x, v, image, h, mask, bit, n, sc, slot):
        """v -= omega x (x_unwrapped - xcm), omega = sc[slot:slot+3], xcm = sc[slot+3:slot+6]."""
        i = cuda.grid(1)
        if i >= n or (mask[i] & bit) == 0:
            return
        wx, wy, wz = S(sc[slot]), S(sc[slot + 1]), S(sc[slot + 2])
        i0, i1, i2 = S(image[0, i]), S(image[1, i]), S(image[2, i])
        ux = x[0, i] + h[0] * i0
        uy = x[1, i] + h[1] * i1
        uz = x[2, i] + h[2] * i2
        if tri:
            ux = ux + h[5] * i1 + h[4] * i2
            uy = uy + h[3] * i2
        dx = ux - S(sc[slot + 3])
        dy = uy - S(sc[slot + 4])
        dz = uz - S(sc[slot + 5])
        v[0, i] -= wy * dz - wz * dy
        v[1, i] -= wz * dx - wx * dz
        v[2, i] -= wx * dy - wy * dx
    return group_remove_rotation


def make_group_kernels(prec):
    if prec.mode in _CACHE:
        return _CACHE[prec.mode]
    S = prec.store
    HALF = S(0.5)
    tree = _tree_dev

    group_partial = make_partial(False)

    def group_final(partial, nrows, nb, scale, sc, slot):
        """One block: sc[slot + r] = scale * sum of partial[r, 0:nb]."""
        sh = cuda.shared.array((GROUP_ROWS, BLOCK), float64)
        t = cuda.threadIdx.x
        for r in range(nrows):
            a = 0.0
            for k in range(t, nb, BLOCK):
                a += partial[r, k]
            sh[r, t] = a
        tree(sh, t, nrows)
        if t == 0:
            for r in range(nrows):
                sc[slot + r] = scale * sh[r, 0]

    def group_scale(v, mask, bit, n, sc, slot):
        i = cuda.grid(1)
        if i < n and (mask[i] & bit) != 0:
            fac = S(sc[slot])
            for d in range(3):
                v[d, i] *= fac

    def group_scale3(v, mask, bit, n, sc, slot):
        i = cuda.grid(1)
        if i < n and (mask[i] & bit) != 0:
            for d in range(3):
                v[d, i] *= S(sc[slot + d])

    def group_add(a, mask, bit, n, sc, slot):
        i = cuda.grid(1)
        if i < n and (mask[i] & bit) != 0:
            for d in range(3):
                a[d, i] += S(sc[slot + d])

    def group_set(a, mask, bit, n, dim, value):
        i = cuda.grid(1)
        if i < n and (mask[i] & bit) != 0:
            a[dim, i] = value

    def group_reflect(x, v, mask, bit, n, dim, hi, coord):
        """Mirror x[dim] about ``coord`` past the wall (hi: x > coord), flip v[dim]."""
        i = cuda.grid(1)
        if i >= n or (mask[i] & bit) == 0:
            return
        xi = x[dim, i]
        if hi != 0:
            if xi > coord:
                x[dim, i] = coord - (xi - coord)
                v[dim, i] = -v[dim, i]
        elif xi < coord:
            x[dim, i] = coord + (coord - xi)
            v[dim, i] = -v[dim, i]

    group_remove_rotation = make_remove_rotation(S, False)

    def langevin_forces(v, f, types, ids, n, slots, rnd, g1, g2, tsqrt, fran):
        """f += gfactor1 v + gfactor2 tsqrt (u - 1/2), u = rnd[3 slot + d], slot = slots[id]
        (-1: not in the stream); the random part also goes to ``fran`` for zero yes."""
        i = cuda.grid(1)
        if i >= n:
            return
        k = slots[ids[i]]
        if k < 0:
            for d in range(3):
                fran[d, i] = 0.0
            return
        t = types[i]
        gamma1 = S(g1[t])
        gamma2 = S(g2[t] * tsqrt)
        for d in range(3):
            fr = gamma2 * (S(rnd[3 * k + d]) - HALF)
            f[d, i] += gamma1 * v[d, i] + fr
            fran[d, i] = fr

    out = {"group_partial": group_partial, "group_final": group_final, "group_scale": group_scale,
           "group_scale3": group_scale3,
           "group_add": group_add, "group_set": group_set, "group_reflect": group_reflect, "group_remove_rotation": group_remove_rotation,
           "langevin_forces": langevin_forces, "ranmars_draw": ranmars_draw, "rows_partial": rows_partial}
    _CACHE[prec.mode] = out
    return out


# inline: lets compile_ptx type the call without a GPU context (as pair_kernels.py)
_fill_device = cuda.jit(device=True, inline=True)(ranmars_fill)


def ranmars_draw(rng, out, count):
    """One thread advances LAMMPS's RanMars (state ``rng``, 101 float64) by ``count`` draws:
    the stream is sequential by definition, and one thread keeps it on the device."""
    if cuda.grid(1) == 0:
        _fill_device(rng, out, count)


def rows_partial(rows, nrows, n, partial):
    """Block sums of the float64 rows (nrows <= GROUP_ROWS, N columns) into partial."""
    sh = cuda.shared.array((GROUP_ROWS, BLOCK), float64)
    t = cuda.threadIdx.x
    for r in range(nrows):
        a = 0.0
        for k in range(cuda.blockIdx.x * BLOCK + t, n, cuda.gridDim.x * BLOCK):
            a += rows[r, k]
        sh[r, t] = a
    _tree_dev(sh, t, nrows)
    if t == 0:
        for r in range(nrows):
            partial[r, cuda.blockIdx.x] = sh[r, 0]


@functools.lru_cache(maxsize=None)
def program_kernel(program):
    """The one-thread kernel that runs the scalar program ``program(s, a, b)`` on the device."""
    dev = cuda.jit(device=True, inline=True)(with_device_calls(program))

    def run_program(s, a, b):
        if cuda.grid(1) == 0:
            dev(s, a, b)
    return run_program


def signatures(S, S1, S2, I1, I2, L1, i64):
    F1, F2 = cuda_types_f64()
    return {
        "group_partial": [(i64, i64, S2, S2, I2, S1, I1, S1, I1, i64, i64, F1, i64, F2)],
        "group_final": [(F2, i64, i64, float64, F1, i64)],
        "group_scale": [(S2, I1, i64, i64, F1, i64)],
        "group_scale3": [(S2, I1, i64, i64, F1, i64)],
        "group_add": [(S2, I1, i64, i64, F1, i64)],
        "group_set": [(S2, I1, i64, i64, i64, S)],
        "group_reflect": [(S2, S2, I1, i64, i64, i64, i64, S)],
        "group_remove_rotation": [(S2, S2, I2, S1, I1, i64, i64, F1, i64)],
        "langevin_forces": [(S2, S2, I1, L1, i64, I1, F1, F1, F1, float64, F2)],
        "ranmars_draw": [(F1, F1, i64)],
        "rows_partial": [(F2, i64, i64, F2)],
    }


def cuda_types_f64():
    from numba import types
    return types.Array(float64, 1, "C"), types.Array(float64, 2, "C")


# --- scalar programs that call helpers (fix temp/csvr's random draws) ---------------------------

# --- fixes14 kernels: viscous, gravity, spring, spring/self, recenter, walls ------------------
# Layout and precision as above; per-atom energies and wall forces go to float64 rows (N
# columns) summed by rows_partial + group_final, so the sums stay on the device.

def make_fix14_kernels(prec):
    key = ("fix14", prec.mode)
    if key in _CACHE:
        return _CACHE[key]
    from ...wallmath import wall_terms
    S = prec.store
    terms = cuda.jit(device=True, inline=True)(wall_terms)

    def group_drag(v, f, types, mask, bit, n, gamma):
        """f -= gamma[type] v."""
        i = cuda.grid(1)
        if i < n and (mask[i] & bit) != 0:
            g = S(gamma[types[i]])
            for d in range(3):
                f[d, i] -= g * v[d, i]

    def group_add_mass(a, types, mass, mask, bit, n, sc, slot):
        """a += m[type] sc[slot:slot+3]."""
        i = cuda.grid(1)
        if i < n and (mask[i] & bit) != 0:
            m = mass[types[i]]
            for d in range(3):
                a[d, i] += m * S(sc[slot + d])

    def spring_self(x, image, L, f, ids, mask, bit, n, xorig, k, fx, fy, fz, rows):
        """f -= k (x_unwrapped - x0[id]) on flagged components; rows[0, i] = k dx.dx."""
        i = cuda.grid(1)
        if i >= n:
            return
        rows[0, i] = 0.0
        if (mask[i] & bit) == 0:
            return
        kk = S(k)
        s = 0.0
        for d in range(3):
            on = fx if d == 0 else (fy if d == 1 else fz)
            if on != 0:
                dx = float64(x[d, i] + S(image[d, i]) * L[d]) - xorig[3 * ids[i] + d]
                f[d, i] -= kk * S(dx)
                s += dx * dx
        rows[0, i] = k * s

    def wall_force(x, f, mask, bit, n, style, dim, side, coord, c, cutoff, rows):
        """One wall: f[dim] -= side fwall; rows 0, 1, 2 = energy, wall force, on-or-behind."""
        i = cuda.grid(1)
        if i >= n:
            return
        rows[0, i] = 0.0
        rows[1, i] = 0.0
        rows[2, i] = 0.0
        if (mask[i] & bit) == 0:
            return
        xi = float64(x[dim, i])
        delta = xi - coord if side < 0.0 else coord - xi
        if delta >= cutoff:
            return
        if delta <= 0.0:
            rows[2, i] = 1.0
            return
        fwall, e = terms(style, delta, c)
        fwall = side * fwall
        f[dim, i] -= S(fwall)
        rows[0, i] = e
        rows[1, i] = fwall

    out = {"group_drag": group_drag, "group_add_mass": group_add_mass, "spring_self": spring_self,
           "wall_force": wall_force}
    _CACHE[key] = out
    return out


def fix14_signatures(S, S1, S2, I1, I2, L1, i64):
    F1, F2 = cuda_types_f64()
    return {
        "group_drag": [(S2, S2, I1, I1, i64, i64, F1)],
        "group_add_mass": [(S2, I1, S1, I1, i64, i64, F1, i64)],
        "spring_self": [(S2, I2, S1, S2, L1, I1, i64, i64, F1, float64, i64, i64, i64, F2)],
        "wall_force": [(S2, S2, I1, i64, i64, i64, i64, float64, float64, F1, float64, F2)],
    }


class Fix14DeviceOps:
    """The CUDABackend's primitives of fix viscous, gravity, spring, spring/self, recenter and
    the walls (Backend's host versions: backends/host_groups.py)."""

    def _origin_frame(self, xorig):
        """Per-id absolute positions (3 per id, float64) in the device's position frame: the
        same array when the origin is zero, else a shifted copy made once per array (single
        precision: see origin.py)."""
        if not self.origin.any():
            return xorig.data
        cache = self.__dict__.setdefault("_xorig_frames", {})
        hit = cache.get(id(xorig))
        if hit is None or hit[0] is not xorig:
            vals = np.asarray(xorig.values(), dtype=np.float64).reshape(-1, 3) - self.origin
            hit = cache[id(xorig)] = (xorig, cuda.to_device(np.ascontiguousarray(vals.reshape(-1))))
        return hit[1]

    def _rows14(self, nrows):
        rows = getattr(self, "_fix14_rows", None)
        if rows is None or rows.shape[1] < max(self.n, 1):
            rows = self._fix14_rows = cuda.device_array((3, max(self.n, 1)), dtype=np.float64)
        return rows

    def _sum_rows14(self, rows, nrows, sc, slot, scale=1.0):
        from .reduce import REDUCE_BLOCKS
        from .precision import blocks
        nb = min(REDUCE_BLOCKS, blocks(self.n))
        self._launch(self.k.rows_partial, nb, rows, nrows, self.n, self.group_partials)
        self._launch(self.k.group_final, 1, self.group_partials, nrows, nb, float(scale), sc.data, int(slot))

    def group_drag(self, state, bit, gamma):
        from .precision import blocks
        self._launch(self.k.group_drag, blocks(self.n), self.v, self.f, self.types, self.mask, int(bit), self.n,
                     gamma.data)

    def group_add_mass(self, state, bit, which, sc, slot):
        from .precision import blocks
        self._launch(self.k.group_add_mass, blocks(self.n), self.v if which == "v" else self.f, self.types,
                     self.mass, self.mask, int(bit), self.n, sc.data, int(slot))

    def group_translate(self, state, bit, sc, slot):
        from .precision import blocks
        self._launch(self.k.group_add, blocks(self.n), self.x, self.mask, int(bit), self.n, sc.data, int(slot))

    def group_spring_self(self, state, bit, xorig, k, flags, sc, slot):
        from .precision import blocks
        rows = self._rows14(1)
        fx, fy, fz = (int(f != 0) for f in flags)
        self._launch(self.k.spring_self, blocks(self.n), self.x, self.image, self.L, self.f, self.ids, self.mask,
                     int(bit), self.n, self._origin_frame(xorig), float(k), fx, fy, fz, rows)
        self._sum_rows14(rows, 1, sc, slot, 0.5)

    def group_wall(self, state, bit, style, dim, side, coord, coeff, cutoff, sc, slot):
        from .precision import blocks
        rows = self._rows14(3)
        self._launch(self.k.wall_force, blocks(self.n), self.x, self.f, self.mask, int(bit), self.n, int(style),
                     int(dim), float(side), float(coord - self.origin[dim]), coeff.data, float(cutoff), rows)
        self._sum_rows14(rows, 3, sc, slot)


# --- devcomp: fix virials (fix_modify virial) and the reductions of global computes ----------
# Layout and precision as above: per-atom float64 rows (N columns) summed by rows_partial +
# group_final into a float64 scalar array, so only the sums the caller reads come back.
# Kernels are compiled on first use (cuda.jit of the plain functions below).
# Unwrapped positions (fix addforce's virial, compute msd) in any box and precision: unwrap
# (the device's box, orthogonal or triclinic) plus the origin, added per atom in float64. In
# single precision the stored x is float32 relative to the origin (spacing eps32 L / 2, not
# eps32 |origin|); widened to float64 and shifted there, the absolute value carries only that
# rounding, so the sums (and msd's differences against its float64 absolute table) agree
# with the cpu backend's float64 master positions to single precision's resolution, at any
# offset of the box. In double and mixed the origin is zero and the rows are as before.

def unwrapped_rows(x, image, h, tri, mask, bit, n, o0, o1, o2, rows):
    """rows[0:3, i] = the absolute unwrapped position of group atom i (0 outside the group):
    unwrap's device frame plus the origin (o, float64; zero but in single precision)."""
    i = cuda.grid(1)
    if i >= n:
        return
    on = (mask[i] & bit) != 0
    ux, uy, uz = _unwrap_dev(x, image, h, tri, i)
    rows[0, i] = ux + o0 if on else 0.0
    rows[1, i] = uy + o1 if on else 0.0
    rows[2, i] = uz + o2 if on else 0.0


def make_wall_virial(prec):
    from ...wallmath import wall_terms
    terms = cuda.jit(device=True, inline=True)(wall_terms)

    def wall_virial_rows(x, mask, bit, n, style, dim, side, coord, c, cutoff, rows):
        """rows[0, i] = fwall delta of group atom i within the wall's cutoff (LAMMPS's vn of
        v_tally(dim, i, vn), float64), 0 elsewhere."""
        i = cuda.grid(1)
        if i >= n:
            return
        rows[0, i] = 0.0
        if (mask[i] & bit) == 0:
            return
        xi = float64(x[dim, i])
        delta = xi - coord if side < 0.0 else coord - xi
        if delta >= cutoff or delta <= 0.0:
            return
        fwall, e = terms(style, delta, c)
        rows[0, i] = fwall * delta
    return wall_virial_rows


def vacf_rows(v, ids, mask, bit, n, vorig, rows):
    """rows[0:3, i] = v0_d[id] v_d of group atom i, rows[3, i] their sum (float64; v0 a per-id
    table, 3 id + d); 0 outside the group."""
    i = cuda.grid(1)
    if i >= n:
        return
    on = (mask[i] & bit) != 0
    k = 3 * ids[i]
    t = 0.0
    for d in range(3):
        p = vorig[k + d] * float64(v[d, i]) if on else 0.0
        rows[d, i] = p
        t += p
    rows[3, i] = t


def msd_rows(x, image, h, tri, ids, mask, bit, n, o0, o1, o2, xorig, sc, slot, rows):
    """rows[0:3, i] = dx_d^2, dx = x_unwrapped - sc[slot:slot+3] (a centre) - x0[id], rows[3, i]
    their sum, for group atoms (LAMMPS's order of the differences); 0 elsewhere. x_unwrapped is
    absolute (unwrap plus the origin o), as the centre and the table x0 (3 id + d)."""
    i = cuda.grid(1)
    if i >= n:
        return
    on = (mask[i] & bit) != 0
    k = 3 * ids[i]
    ux, uy, uz = _unwrap_dev(x, image, h, tri, i)
    t = 0.0
    for d in range(3):
        u = ux + o0 if d == 0 else (uy + o1 if d == 1 else uz + o2)
        dx = u - sc[slot + d] - xorig[k + d]
        q = dx * dx if on else 0.0
        rows[d, i] = q
        t += q
    rows[3, i] = t


class DevCompDeviceOps:
    """The CUDABackend's primitives of fix_modify virial and the device-reduced computes (vacf,
    msd); host versions in backends/host_groups.py (HostGroupOps)."""

    def _devcomp_kernel(self, name, fn):
        cache = self.__dict__.setdefault("_devcomp_kernels", {})
        if name not in cache:
            cache[name] = cuda.jit(fn)
        return cache[name]

    def _rows_devcomp(self):
        rows = getattr(self, "_devcomp_rows", None)
        if rows is None or rows.shape[1] < max(self.n, 1):
            rows = self._devcomp_rows = cuda.device_array((4, max(self.n, 1)), dtype=np.float64)
        return rows

    def _unmap_args(self):
        """(h, tri, o0, o1, o2) of unwrap + origin: the box as the device holds it (h in a
        triclinic box, else L) and the single-precision origin (float64, zero otherwise)."""
        from .fix_rows import origin_args
        return (self.h if self.triclinic else self.L, int(self.triclinic), *origin_args(self))

    def group_sum_unwrapped(self, state, bit, sc, slot):
        from .precision import blocks
        h, tri, o0, o1, o2 = self._unmap_args()
        rows = self._rows_devcomp()
        self._launch(self._devcomp_kernel("unwrapped_rows", unwrapped_rows), blocks(self.n), self.x, self.image,
                     h, tri, self.mask, int(bit), self.n, o0, o1, o2, rows)
        self._sum_rows14(rows, 3, sc, slot)

    def group_wall_virial(self, state, bit, style, dim, side, coord, coeff, cutoff, sc, slot):
        from .precision import blocks
        rows = self._rows_devcomp()
        kern = self._devcomp_kernel("wall_virial_rows", make_wall_virial(self.prec))
        # the wall plane in the device frame (relative to the origin in single precision)
        self._launch(kern, blocks(self.n), self.x, self.mask, int(bit), self.n, int(style), int(dim), float(side),
                     float(coord - self.origin[dim]), coeff.data, float(cutoff), rows)
        self._sum_rows14(rows, 1, sc, slot)

    def group_vacf(self, state, bit, vorig, sc, slot):
        from .precision import blocks
        rows = self._rows_devcomp()
        self._launch(self._devcomp_kernel("vacf_rows", vacf_rows), blocks(self.n), self.v, self.ids, self.mask,
                     int(bit), self.n, vorig.data, rows)
        self._sum_rows14(rows, 4, sc, slot)

    def group_msd(self, state, bit, xorig, sc, shift_slot, slot):
        from .precision import blocks
        h, tri, o0, o1, o2 = self._unmap_args()
        rows = self._rows_devcomp()
        self._launch(self._devcomp_kernel("msd_rows", msd_rows), blocks(self.n), self.x, self.image, h, tri,
                     self.ids, self.mask, int(bit), self.n, o0, o1, o2, xorig.data, sc.data, int(shift_slot), rows)
        self._sum_rows14(rows, 4, sc, slot)
