"""Group sums of unwrapped positions and fix momentum's rotation removal in a triclinic box
(Backend.group_reduce "mx" / "angmom" / "inertia", group_remove_rotation).

The unwrapped position is LAMMPS's unmap: x + h0 ix + h5 iy + h4 iz, y + h1 iy + h3 iz,
z + h2 iz (State.unwrapped's order). Layout as groups.py: x, v (3, N) storage dtype, image
(3, N) int32, h (6,) storage dtype (LAMMPS's lx ly lz yz xz xy), ``sc`` float64, ``partial``
(GROUP_ROWS, REDUCE_BLOCKS) float64. Sums in float64 in groups.py's fixed order (the unmap
and the moment accumulation are groups.py's unwrap and moment, shared with the orthogonal
kernel); the velocity update in the storage dtype, the orthogonal kernel's body
(groups.make_remove_rotation).
"""
from numba import float64

from .groups import make_partial, make_remove_rotation

_CACHE = {}


def make_tri_group_kernels(prec):
    if prec.mode in _CACHE:
        return _CACHE[prec.mode]
    S = prec.store

    # groups.py's kernels with the triclinic unmap (one body each: groups.make_*)
    group_partial_tri = make_partial(True)
    remove_rotation_tri = make_remove_rotation(S, True)

    _CACHE[prec.mode] = {"group_partial_tri": group_partial_tri, "remove_rotation_tri": remove_rotation_tri}
    return _CACHE[prec.mode]


def signatures(S1, S2, I1, I2, i64):
    from numba import types
    F1, F2 = types.Array(float64, 1, "C"), types.Array(float64, 2, "C")
    return {"group_partial_tri": [(i64, i64, S2, S2, I2, S1, I1, S1, I1, i64, i64, F1, i64, F2)],
            "remove_rotation_tri": [(S2, S2, I2, S1, I1, i64, i64, F1, i64)]}
