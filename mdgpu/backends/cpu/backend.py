"""CPU backend: host numpy state, numba kernels (``parallel=True``, ``cache=True``)."""
from __future__ import annotations

import math

import numba
import numpy as np

from ...errors import MdgpuError
from ..base import Backend, ForceResult, check_resolution, position_origin
from ..host_groups import HostGroupOps
from .. import box_change
from . import cells, ghosts, integrate, neighbors, pair_kernels


def precompile(kernel, args):
    """Compile ``kernel`` (a numba dispatcher) for the types of ``args`` without running it."""
    kernel.compile(tuple(numba.typeof(a) for a in args))


class Buffers:
    """Arrays kept across neighbour builds (fresh multi-MB allocations page-fault on every
    build); a request larger than the capacity reallocates with 25% headroom."""

    def __init__(self):
        self._arrays = {}

    def get(self, name, shape, dtype):
        size = math.prod(int(v) for v in shape)
        arr = self._arrays.get(name)
        if arr is None or arr.size < size or arr.dtype != dtype:
            arr = np.empty(int(size * 1.25) + 16, dtype=dtype)
            self._arrays[name] = arr
        return arr[:size].reshape(shape)


class CPUBackend(HostGroupOps, Backend):
    name = "cpu"
    jit_programs = True

    def __init__(self, precision="double", threads=None):
        super().__init__(precision, threads)
        # double: LAMMPS's numbers digit for digit. mixed / single: float32 pair math; single
        # also float32 positions, force buffers, integration (pair_kernels.py).
        self.pair_dtype = np.float64 if precision == "double" else np.float32
        self.acc_dtype = np.float32 if precision == "single" else np.float64
        self._max_threads = int(threads) if threads is not None else numba.config.NUMBA_NUM_THREADS
        numba.set_num_threads(self._max_threads)
        self._count = None
        self._checked = False
        self.bufs = Buffers()

    @property
    def nthreads(self) -> int:
        return numba.get_num_threads()

    # Below this many atoms a step is a few hundred microseconds of work, and waking a second
    # thread for each of the ~5 parallel regions per step costs more than it saves (and on a
    # loaded machine a region waits for a descheduled thread: measured 35 ms/step instead of
    # 1.2 ms for 500 atoms on 2 busy cores).
    SERIAL_BELOW = 4000

    def attach(self, state, tables, skin):
        numba.set_num_threads(1 if state.natoms < self.SERIAL_BELOW else self._max_threads)
        self.tables = tables
        self.skin = skin
        check_resolution(state.box, skin, self.precision)
        # single: the float32 positions' origin (the box's lower corner at set-up; zero otherwise)
        self.origin = position_origin(state.box, self.precision)
        cutneigh = np.where(tables.cut > 0, tables.cut + skin, 0.0)
        self.cutneighsq = np.ascontiguousarray(cutneigh * cutneigh)
        self.cutneigh_max = tables.cut_max + skin
        self._count = None
        # The style's drivers (compiled or loaded from numba's cache on first use) and its
        # tables in the pair dtype.
        P = self.pair_dtype
        self.coeff = np.ascontiguousarray(tables.coeff, dtype=P)
        self.cutsq = np.ascontiguousarray(tables.cutsq, dtype=P)
        self.p11 = tuple(tables.params(self.coeff, 1, 1))
        self.drivers = {ev: pair_kernels.kernels(tables.evaluate, tables.params, self.precision, ev)
                        for ev in (False, True)}
        # First guess at the row length: 1.5x the expected half-list count at this density.
        rho = state.natoms / state.box.volume if state.natoms else 0.0
        guess = 1.5 * 0.5 * rho * 4.0 / 3.0 * math.pi * min(self.cutneigh_max, 1e4) ** 3
        self.stride = int(min(guess, 1e6)) + 16  # grows on overflow; a guess only

    def _binning(self, state):
        """(coordinates, lo, L, cutoff per dimension) the cells and ghosts are made in: box
        coordinates for an orthogonal box; for a triclinic box fractional (lamda) ones, lo 0
        and L 1, where the cutoff's reach in dimension d is cut / (the box's width across
        d), so a cell at least half that wide holds every partner within two cells."""
        box, cut = state.box, self.cutneigh_max
        if not box.triclinic:
            return state.x, np.asarray(box.lo, dtype=np.float64), box.lengths, np.full(3, cut)
        return box.x2lamda(state.x), np.zeros(3), np.ones(3), box.lamda_cutoff(cut)

    def _check_box(self, state):
        """Refuse a box so small against the list cutoff that the periodic images cannot be held."""
        L, cut = state.box.lengths, self.cutneigh_max
        reach = state.box.lamda_cutoff(cut) if state.box.triclinic else cut / L
        layers = [2.0 * math.ceil(min(reach[d], 1e12)) + 1 if state.box.image_periodic[d] else 1 for d in range(3)]
        if max(state.natoms, 1) * layers[0] * layers[1] * layers[2] > 2e8:
            raise MdgpuError(f"the box ({' x '.join(f'{v:.6g}' for v in L)}) is too small for the neighbour "
                             f"cutoff {cut:.6g}: each atom would need {layers[0] * layers[1] * layers[2]:.3g} "
                             "periodic images")

    def _check_blowup(self, state):
        """Before a build wraps atoms: an atom displaced by more than half the shortest box
        length since the last build (or not finite) means the run blew up; wrapping it would
        hide that (and overflow the image flags), so stop with the atom named."""
        if self._checked or self._count is None or state.natoms == 0 or len(self.xhold) != state.natoms:
            return
        self._checked = True
        d = state.x - self.xhold
        d2 = np.einsum("ij,ij->i", d, d)
        k = int(np.argmax(d2)) if np.isfinite(d2).all() else int(np.argmin(np.isfinite(d2)))
        limit = max(0.5 * float(state.box.lengths.min()), self.cutneigh_max)
        if not d2[k] <= limit * limit:
            raise MdgpuError(f"atom {int(state.ids[k])} moved {math.sqrt(d2[k]):.6g} since the last neighbour "
                             f"list build, more than {limit:.6g}: the system blew up (timestep too large?)")

    def build_neighbors(self, state):
        self._check_blowup(state)
        self._checked = False
        state.wrap()
        box = state.box
        self._check_box(state)
        xb, lo, L, cut = self._binning(state)
        self.src, self.img = ghosts.build_ghosts(xb, lo, lo + L, cut, box.image_periodic)
        n = state.natoms
        ng = len(self.src)
        b = self.bufs
        self.xall = b.get("xall", (n + ng, 3), np.float64)
        ghosts.ghost_positions(box, state.x, self.xall, self.src, self.img)
        self.types_all = b.get("types_all", (n + ng,), np.int32)
        self.types_all[:n] = state.types
        self.types_all[n:] = state.types[self.src]
        self.owner = b.get("owner", (n + ng,), np.int32)
        self.owner[:n] = np.arange(n, dtype=np.int32)
        self.owner[n:] = self.src
        grid = cells.Grid(lo, L, cut)
        cell_of = b.get("cell_of", (n + ng,), np.int64)
        cells.assign_cells(xb, self.src, self.img, lo, grid.size, grid.nc, grid.margin, grid.dims, cell_of)
        cell_start, cell_atoms, keys = cells.sort_cells(cell_of, grid, b)
        self._nbr, self._nbro, self._count, self.stride = neighbors.build_half_list(
            self.xall, self.types_all, self.owner, n, grid, cell_of, cell_start, cell_atoms, self.cutneighsq, self.stride, b,
            keys)
        nchunk = max(1, self.nthreads)
        self.bounds = pair_kernels.balanced_bounds(self._count, nchunk)
        self.fbuf = b.get("fbuf", (nchunk, n, 3), self.acc_dtype)
        self.acc = np.zeros((nchunk, 8))
        self.tmp = b.get("tmp", (nchunk, 3, self.stride), self.pair_dtype)
        if self.precision == "single":
            self.xall32 = b.get("xall32", (n + ng, 3), np.float32)
        self.xhold = b.get("xhold", (n, 3), np.float64)
        self.xhold[:] = state.x
        self.lo_hold, self.hi_hold = np.array(box.lo, dtype=np.float64), np.array(box.hi, dtype=np.float64)
        self.corners_hold = box_change.corners(box) if box.triclinic else None

    def compute_forces(self, state, energy, virial, peratom=False):
        if self.precision == "single":
            ghosts.ghost_positions(state.box, state.x, self.xall32, self.src, self.img, self.origin)
            xk = self.xall32
        else:
            ghosts.ghost_positions(state.box, state.x, self.xall, self.src, self.img)
            xk = self.xall
        driver, args = self._pair_call(state, xk, bool(energy or virial))
        driver(*args)
        if self.precision == "single":
            pair_kernels.reduce_buffers32(self.fbuf, state.f)
        else:
            pair_kernels.reduce_buffers(self.fbuf, state.f)
        e = float(self.acc[:, 0].sum()) if energy else None
        w = self.acc[:, 1:7].sum(axis=0) if virial else None
        res = ForceResult(e, w, finite=bool(np.isfinite(self.acc[:, 7]).all()))
        if peratom:
            res.eatom, res.vatom = self._tally_peratom(state, xk)
        return res

    def _pair_call(self, state, xk, ev):
        """(driver, arguments) of this step's pair kernel: one type has a scalar cutoff and the
        vectorised loop."""
        one_type, multi_type = self.drivers[ev]
        if state.ntypes == 1:
            return one_type, (xk, self._nbro, state.natoms, self._nbr, self._count, self.stride, self.bounds,
                              self.p11, self.cutsq[1, 1], self.fbuf, self.tmp, self.acc)
        return multi_type, (xk, self.types_all, self._nbro, state.natoms, self._nbr, self._count, self.stride,
                            self.bounds, self.coeff, self.cutsq, self.fbuf, self.acc)

    def warm_up(self, state, dtv, dtf):
        """Compile (or load from numba's cache) the kernels a run's steps call, without calling
        them, so that no compilation falls inside the Loop time: the force-only pair driver,
        the nve integrators (all atoms and a group), the reduction and the displacement check.
        The calls are built by the same methods the steps use, so their types are the steps'."""
        xk = self.xall32 if self.precision == "single" else self.xall
        precompile(*self._pair_call(state, xk, False))
        for bit in (1, 2):
            precompile(*self._initial_call(state, dtv, dtf, bit))
            precompile(*self._final_call(state, dtf, bit))
        red = pair_kernels.reduce_buffers32 if self.precision == "single" else pair_kernels.reduce_buffers
        precompile(red, (self.fbuf, state.f))
        precompile(integrate.count_moved, (state.x, self.xhold, 1.0))

    def _tally_peratom(self, state, xk):
        """Per-atom energy (N) and virial (N x 6) of the current list, a second pass over it."""
        tally = pair_kernels.peratom_kernel(self.tables.evaluate, self.tables.params, self.precision)
        n = state.natoms
        ebuf = self.bufs.get("ebuf", (len(self.bounds) - 1, n, 7), np.float64)
        tally(xk, self.types_all, self._nbro, n, self._nbr, self._count, self.stride, self.bounds,
              self.coeff, self.cutsq, ebuf)
        tot = ebuf.sum(axis=0) if ebuf.shape[0] > 1 else ebuf[0].copy()
        return np.ascontiguousarray(tot[:, 0]), np.ascontiguousarray(tot[:, 1:7])

    def _initial_call(self, state, dtv, dtf, bit):
        """(kernel, arguments) of the nve first half for group ``bit``."""
        if bit != 1:  # a group other than all (bit 0 is set on every atom)
            return integrate.nve_initial_group, (state.x, state.v, state.f, state.types, state.mass, dtf, dtv,
                                                 state.mask, bit)
        if self.precision == "single":
            f32 = np.float32
            return integrate.nve_initial32, (state.x, state.v, state.f, state.types, state.mass.astype(f32),
                                             f32(dtf), f32(dtv), self.origin)
        return integrate.nve_initial, (state.x, state.v, state.f, state.types, state.mass, dtf, dtv)

    def _final_call(self, state, dtf, bit):
        """(kernel, arguments) of the nve second half for group ``bit``."""
        if bit != 1:
            return integrate.nve_final_group, (state.v, state.f, state.types, state.mass, dtf, state.mask, bit)
        if self.precision == "single":
            return integrate.nve_final32, (state.v, state.f, state.types, state.mass.astype(np.float32),
                                           np.float32(dtf))
        return integrate.nve_final, (state.v, state.f, state.types, state.mass, dtf)

    def initial_integrate(self, state, dtv, dtf, bit=1):
        kernel, args = self._initial_call(state, dtv, dtf, bit)
        kernel(*args)

    def final_integrate(self, state, dtf, bit=1):
        kernel, args = self._final_call(state, dtf, bit)
        kernel(*args)

    def segment_runner(self, sim, last_step, every, callback):
        """Compiled run segments for this run (segments.py), or None: every step in Python."""
        from .segments import Segments
        return Segments.for_run(sim, last_step, every, callback)

    def moved_too_far(self, state, half_skin):
        trigger = half_skin * half_skin
        if box_change.checks_box(state.box):
            if state.box.triclinic:
                trigger = box_change.trigger_sq_tri(state.box, self.corners_hold, 2.0 * half_skin)
            else:
                trigger = box_change.trigger_sq(state.box, self.lo_hold, self.hi_hold, 2.0 * half_skin)
        return integrate.count_moved(state.x, self.xhold, trigger) > 0

    def virial_into(self, state, sc, slot):
        # the sum compute_forces returned as ForceResult.virial, from the same accumulators
        sc.data[slot:slot + 6] = self.acc[:, 1:7].sum(axis=0)

    def sort_atoms(self, state):
        """Reorder atoms into cell order (cells of half the list cutoff) for cache locality."""
        if state.natoms < 2:
            return
        self._check_blowup(state)
        self._check_box(state)
        state.wrap()
        xb, lo, L, cut = self._binning(state)
        grid = cells.Grid(lo, L, cut)
        c = np.floor((xb - lo) / grid.size).astype(np.int64)
        c = np.clip(c, 0, grid.nc - 1)
        key = (c[:, 2] * grid.nc[1] + c[:, 1]) * grid.nc[0] + c[:, 0]
        order = np.argsort(key, kind="stable")
        state.permute(order)

    def closest_pair(self, state):
        ghosts.ghost_positions(state.box, state.x, self.xall, self.src, self.img)
        return neighbors.closest_pair(self.xall, self._nbro, self._nbr, self._count, self.stride)

    def neighbor_count(self):
        return 0 if self._count is None else int(self._count.sum())

    def ghost_count(self):
        return 0 if self._count is None else len(self.src)
