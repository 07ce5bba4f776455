"""Every device kernel of the backend with the argument types the backend launches it with.

``KERNELS`` lists (name, python function or per-precision factory key, signature builder).
``Kernels(prec)`` jit-compiles them lazily for launching; ``signatures(prec)`` gives the
numba signatures that ``compile_ptx`` checks in the tests (``tests/test_cuda_ptx.py``),
so a kernel that does not compile for sm_80/sm_90 in some precision fails CI without a GPU.
Scalars: Python ints are int64, float scalars are passed in the storage dtype.
"""
from __future__ import annotations

import numpy as np
from numba import cuda, from_dtype, types

from . import box_change, box_extent, box_flip, bucket_sort, cell_index, control, counting_sort, fill, groups, integrate
from . import list_to_array, neighbor_list, pair_kernels, radix_sort, reduce, reorder, scan
from . import indent, langevin_ext, min_vectors, region_wall, regrid, stochastic_wall, streaming, tri_groups

i32, i64 = types.int32, types.int64


def arr(dt, ndim=1):
    return types.Array(dt, ndim, "C")


def _t(np_type):
    return from_dtype(np.dtype(np_type))


def _signatures(prec):
    S, P, A = _t(prec.store), _t(prec.pair), _t(prec.acc)
    I1, I2, L1 = arr(i32), arr(i32, 2), arr(i64)
    S1, S2, P2, A2 = arr(S), arr(S, 2), arr(P, 2), arr(A, 2)
    ctl = (I1, i64)
    tables = (arr(P, 3), P2)  # coeff (T+1, T+1, ncoeff), cutsq
    cells = (I1, I1, I1)  # cell_of cell_start cell_atoms
    geom = L1  # records.py: sizes and the cell grid
    f64, F1 = types.float64, arr(types.float64)
    vremap = (S2, I1, i64, *(S,) * 6)  # v, mask, fix deform remap v's group bit, h_rate (storage dtype)
    pair_list = (I1, S2, I1, geom, I2, I1, S2, *tables, *cells, A2, A2)
    pair_cells = (I1, S2, I1, geom, S2, *tables, *cells, A2, A2)
    group = {**groups.signatures(S, S1, S2, I1, I2, L1, i64), **groups.fix14_signatures(S, S1, S2, I1, I2, L1, i64),
             **indent.indent_signatures(S, S1, S2, I1, I2, L1, i64),
             **region_wall.region_wall_signatures(S, S1, S2, I1, I2, L1, i64),
             **streaming.signatures(S1, S2, I1, i64), **tri_groups.signatures(S1, S2, I1, I2, i64),
             **min_vectors.signatures(S1, S2, A2, I1, i64), **langevin_ext.signatures(S, S1, S2, I1, L1, i64),
             **stochastic_wall.signatures(S, S1, S2, I1, L1, i64)}
    return {
        **group,
        "fill_int": [(*ctl, I1, i64, i64)],
        "decide": [(I1, i64, i64, i64, i64)],
        "request_build": [(I1, i64)],
        "open_build": [(I1, i64, i64)],
        "wrap_and_index": [(*ctl, S2, I2, i64, S1, S1, S1, S1, geom, I1, *vremap)],
        "wrap_and_index_tri": [(*ctl, S2, I2, i64, S1, S1, S1, geom, I1, *vremap)],
        "bucket_plain": [(*ctl, I1, i64, I1, I1)],
        "bucket_shared": [(*ctl, I1, i64, I1, I1)],
        "count_lists": [(*ctl, I1, I1, i64, I1)],
        "scatter_lists": [(*ctl, I1, I1, i64, I1, I1)],
        "scan_tiles": [(*ctl, I1, i64, I1, i64, I1)],
        "add_tile_offsets": [(*ctl, I1, i64, I1)],
        "count_cells": [(*ctl, I1, i64, I1)],
        "scatter_counting": [(*ctl, I1, i64, I1, I1, I1)],
        "iota": [(*ctl, I1, i64)],
        "radix_histogram": [(*ctl, I1, i64, i64, i64, I1)],
        "radix_scatter": [(*ctl, I1, I1, i64, i64, i64, I1, I1, I1)],
        "cell_bounds": [(*ctl, I1, i64, i64, I1)],
        "gather_atoms": [(*ctl, I1, i64, S2, S2, I2, I1, L1, I1, I1, S2, S2, I2, I1, L1, I1, I1)],
        "scatter_back": [(*ctl, i64, S2, S2, I2, I1, L1, I1, I1, S2, S2, I2, I1, L1, I1, I1, I1)],
        "build_full_list": [(*ctl, S2, I1, I1, geom, I1, I1, S2, S2, I2, I1)],
        "closest_pair": [(S2, I1, I1, geom, I1, I1, S2, S2, S1, I1)],
        "pair_list": [pair_list],
        "pair_list_ev": [pair_list],
        "pair_cells": [pair_cells],
        "pair_cells_ev": [pair_cells],
        "initial_integrate": [(I1, S2, S2, A2, I1, S1, I1, i64, i64, S, S, S2, S)],
        "final_integrate": [(I1, S2, A2, I1, S1, I1, i64, i64, S)],
        "scaled_initial_integrate": [(I1, S2, S2, A2, I1, S1, I1, i64, i64, S, S, S2, S, arr(types.float64), i64)],
        "final_integrate_mvv": [(I1, S2, A2, I1, S1, I1, i64, i64, S, arr(types.float64, 2))],
        "save_positions": [(*ctl, S2, i64, S2)],
        "kinetic_terms": [(S2, I1, S1, i64, S2)],
        "shrink_wrap": [(*ctl, S2, i64, S1, S1, S1, S1, S1, S1, I1)],
        "count_beyond_fixed": [(I1, S2, i64, S1, S1, I1)],
        "box_new": [(I1, S1, S1, S1, S1, arr(types.float64), arr(types.float64), i64, i64, i64, i64, types.float64)],
        "dilate_atoms": [(S2, I1, i64, i64, arr(types.float64), S1, S1)],
        "box_assign": [(I1, S1, S1, S1, S1, arr(types.float64), types.float64, types.float64, types.float64, types.float64, types.float64, types.float64, types.float64)],
        "box_take": [(S1, S1, S1, S1, arr(types.float64), arr(types.float64), i64)],
        "update_shifts": [(S2, S1, i64, i64, i64)],
        "box_assign_tri": [(S1, S1, S1, S1, S1, *(f64,) * 15)],
        "remap_atoms_tri": [(S2, I1, i64, i64, *(f64,) * 18)],
        "box_moved_tri": [(I1, S2, i64, S2, S1, S1, F1, f64)],
        "flip_atoms_tri": [(S2, I2, i64, i64, i64, i64, S1, S1, S1, i64, i64, i64)],
        "flip_atoms_dev": [(*ctl, S2, I2, i64, I1, S1, S1, S1, i64, i64, i64)],
        "nh_flip": [(*ctl, F1, i64, S1, S1, I1, i64, i64)],
        "update_shifts_tri": [(S2, S1, i64, i64, i64)],
        "save_corners": [(*ctl, S1, S1, F1)],
        "remap_atoms_tri_dev": [(S2, I1, i64, i64, F1, S1, S1)],
        "group_shear": [(S2, I1, i64, i64, F1, i64, f64)],
        "box_remap_tri": [(S1, S1, S1, S1, S1, F1, F1, i64)],
        "stencil_reach": [(*ctl, L1, S1, S1, i64, f64)],
        "regrid_cells": [(*ctl, L1, S1, S1, S1, F1, S1, i64, f64)],
        "save_box": [(*ctl, S1, S1, S1)],
        "box_moved": [(I1, S2, i64, S2, S1, S1, S1, types.float64)],
        "virial_copy": [(A2, arr(types.float64), i64)],
        "sum_rows": [(A2, i64, i64, A2)],  # also the kinetic rows: storage == accumulator dtype
    }


PAIR_KERNELS = ("pair_list", "pair_list_ev", "pair_cells", "pair_cells_ev")


def pyfuncs(prec, pair=None) -> dict:
    """name -> python function for this precision (shared kernels are the same object); the
    pair kernels only with ``pair`` = (evaluate, params) of a style."""
    f = {
        "fill_int": fill.fill_int,
        "decide": control.decide,
        "request_build": control.request_build,
        "open_build": control.open_build,
        "wrap_and_index": cell_index.make_wrap_and_index(prec),
        "wrap_and_index_tri": cell_index.make_wrap_and_index_tri(prec),
        "bucket_plain": bucket_sort.bucket_plain,
        "bucket_shared": bucket_sort.bucket_shared,
        "count_lists": list_to_array.count_lists,
        "scatter_lists": list_to_array.scatter_lists,
        "scan_tiles": scan.scan_tiles,
        "add_tile_offsets": scan.add_tile_offsets,
        "count_cells": counting_sort.count_cells,
        "scatter_counting": counting_sort.scatter_counting,
        "iota": radix_sort.iota,
        "radix_histogram": radix_sort.radix_histogram,
        "radix_scatter": radix_sort.radix_scatter,
        "cell_bounds": radix_sort.cell_bounds,
        "gather_atoms": reorder.gather_atoms,
        "scatter_back": reorder.scatter_back,
        "build_full_list": neighbor_list.build_full_list,
        "closest_pair": neighbor_list.closest_pair,
        "sum_rows": reduce.make_reduce_kernel(prec),
        "box_new": box_change.box_new, "dilate_atoms": box_change.dilate_atoms, "box_assign": box_change.box_assign,
        "box_take": box_change.box_take,
        "update_shifts": box_change.update_shifts, "save_box": box_change.save_box,
        "box_moved": box_change.box_moved, "virial_copy": box_change.virial_copy,
        "box_assign_tri": box_change.box_assign_tri, "update_shifts_tri": box_change.update_shifts_tri,
        "save_corners": box_change.save_corners, "box_remap_tri": box_change.box_remap_tri,
        "stencil_reach": box_change.stencil_reach, "nh_flip": box_flip.nh_flip,
        "regrid_cells": regrid.regrid_cells,
    }
    if pair is not None:
        f.update(pair_kernels.make_pair_kernels(prec, *pair))
    f.update(box_extent.make_box_kernels(prec))
    f.update(box_change.make_tri_kernels(prec))
    f.update(box_flip.make_flip_kernels(prec))
    f.update(streaming.make_streaming_kernels(prec))
    f.update(tri_groups.make_tri_group_kernels(prec))
    f.update(integrate.make_integrate_kernels(prec))
    f.update(groups.make_group_kernels(prec))
    f.update(groups.make_fix14_kernels(prec))
    f.update(indent.make_indent_kernels(prec))
    f.update(region_wall.make_region_wall_kernels(prec))
    f.update(min_vectors.make_min_kernels(prec))
    f.update(langevin_ext.make_langevin_kernels(prec))
    f.update(stochastic_wall.make_stochastic_wall_kernels(prec))
    return f


def signatures(prec, pair=True) -> dict:
    """name -> signatures; without the pair kernels when ``pair`` is false."""
    sigs = _signatures(prec)
    return sigs if pair else {k: v for k, v in sigs.items() if k not in PAIR_KERNELS}


_JIT = {}


class Kernels:
    """Attribute access gives the launchable kernel; one jit dispatcher per python function,
    shared between precision modes when the function is (the dtype-free int kernels)."""

    def __init__(self, prec):
        self.prec = prec
        self._funcs = pyfuncs(prec)
        self.launches = 0

    def set_pair(self, evaluate, params):
        """Make the pair kernels those of this style's evaluator (at attach)."""
        self._funcs.update(pair_kernels.make_pair_kernels(self.prec, evaluate, params))

    def __getattr__(self, name):
        funcs = self.__dict__.get("_funcs")
        if funcs is None or name not in funcs:
            raise AttributeError(name)
        fn = funcs[name]
        key = id(fn)
        if key not in _JIT:
            _JIT[key] = (fn, cuda.jit(fn))  # keep fn alive so its id stays unique
        return _JIT[key][1]
