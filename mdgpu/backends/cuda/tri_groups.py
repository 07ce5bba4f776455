"""Group sums of unwrapped positions and fix momentum's rotation removal in a triclinic box
(Backend.group_reduce "mx" / "angmom" / "inertia", group_remove_rotation).

The unwrapped position is LAMMPS's unmap: x + h0 ix + h5 iy + h4 iz, y + h1 iy + h3 iz,
z + h2 iz (State.unwrapped's order). Layout as groups.py: x, v (3, N) storage dtype, image
(3, N) int32, h (6,) storage dtype (LAMMPS's lx ly lz yz xz xy), ``sc`` float64, ``partial``
(GROUP_ROWS, REDUCE_BLOCKS) float64. Sums in float64 in groups.py's fixed order; the velocity
update in the storage dtype as the orthogonal kernel.
"""
from numba import cuda, float64

from .groups import GROUP_ROWS, Q_ANGMOM, Q_MX
from .precision import BLOCK

_CACHE = {}


def make_tri_group_kernels(prec):
    if prec.mode in _CACHE:
        return _CACHE[prec.mode]
    S = prec.store

    def group_partial_tri(q, nrows, x, v, image, h, types, mass, mask, bit, n, sc, center, partial):
        """groups.py's group_partial for Q_MX, Q_ANGMOM, Q_INERTIA with the triclinic unmap."""
        sh = cuda.shared.array((GROUP_ROWS, BLOCK), float64)
        acc = cuda.local.array(GROUP_ROWS, float64)
        t = cuda.threadIdx.x
        for r in range(GROUP_ROWS):
            acc[r] = 0.0
        cx = cy = cz = 0.0
        if center >= 0:
            cx, cy, cz = sc[center], sc[center + 1], sc[center + 2]
        h0, h1, h2 = float64(h[0]), float64(h[1]), float64(h[2])
        h3, h4, h5 = float64(h[3]), float64(h[4]), float64(h[5])
        for i in range(cuda.blockIdx.x * BLOCK + t, n, cuda.gridDim.x * BLOCK):
            if (mask[i] & bit) == 0:
                continue
            m = float64(mass[types[i]])
            vx, vy, vz = float64(v[0, i]), float64(v[1, i]), float64(v[2, i])
            i0, i1, i2 = float64(image[0, i]), float64(image[1, i]), float64(image[2, i])
            ux = float64(x[0, i]) + h0 * i0 + h5 * i1 + h4 * i2
            uy = float64(x[1, i]) + h1 * i1 + h3 * i2
            uz = float64(x[2, i]) + h2 * i2
            if q == Q_MX:
                acc[0] += m * ux
                acc[1] += m * uy
                acc[2] += m * uz
            else:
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
        for r in range(GROUP_ROWS):
            sh[r, t] = acc[r]
        w = BLOCK // 2
        while w > 0:
            cuda.syncthreads()
            if t < w:
                for r in range(nrows):
                    sh[r, t] += sh[r, t + w]
            w //= 2
        if t == 0:
            for r in range(nrows):
                partial[r, cuda.blockIdx.x] = sh[r, 0]

    def remove_rotation_tri(x, v, image, h, mask, bit, n, sc, slot):
        """v -= omega x (x_unwrapped - xcm), omega = sc[slot:slot+3], xcm = sc[slot+3:slot+6]."""
        i = cuda.grid(1)
        if i >= n or (mask[i] & bit) == 0:
            return
        wx, wy, wz = S(sc[slot]), S(sc[slot + 1]), S(sc[slot + 2])
        i0, i1, i2 = S(image[0, i]), S(image[1, i]), S(image[2, i])
        dx = x[0, i] + h[0] * i0 + h[5] * i1 + h[4] * i2 - S(sc[slot + 3])
        dy = x[1, i] + h[1] * i1 + h[3] * i2 - S(sc[slot + 4])
        dz = x[2, i] + h[2] * i2 - S(sc[slot + 5])
        v[0, i] -= wy * dz - wz * dy
        v[1, i] -= wz * dx - wx * dz
        v[2, i] -= wx * dy - wy * dx

    _CACHE[prec.mode] = {"group_partial_tri": group_partial_tri, "remove_rotation_tri": remove_rotation_tri}
    return _CACHE[prec.mode]


def signatures(S1, S2, I1, I2, i64):
    from numba import types
    F1, F2 = types.Array(float64, 1, "C"), types.Array(float64, 2, "C")
    return {"group_partial_tri": [(i64, i64, S2, S2, I2, S1, I1, S1, I1, i64, i64, F1, i64, F2)],
            "remove_rotation_tri": [(S2, S2, I2, S1, I1, i64, i64, F1, i64)]}
