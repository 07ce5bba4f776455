"""numba.cuda backend: the state lives on the device; the host sees it on sync_to_host only.

Per step the Simulation enqueues: initial_integrate (fused with the displacement check),
the neighbour decision, the gated rebuild, forces, final_integrate. With
``neighbor_step`` (``decides_rebuild_on_device``) none of these reads anything back: the
decision, the rebuild and list-overflow handling stay on the device, and the host learns the
build counts and any list growth at the next sync (thermo / dump steps). The host-driven
path (``moved_too_far`` + ``build_neighbors``) also works, at one small read-back per check.

Launches (``launch``): "numba" calls numba's dispatcher per launch; "prepared" packs each
(kernel, arguments) once and launches through the driver API (``prepared.py``); "auto"
takes prepared where it can run (a GPU) and falls back to numba for good on its first failure
(``launch_path`` / ``launch_fallback`` say which ran and why). Default: ``DEFAULT_LAUNCH``
or the environment's MDGPU_CUDA_LAUNCH. With prepared launches, runs whose fixes describe
their steps (``segment_ops``) replay CUDA graphs of the steps between outputs (graphs.py).

Options: ``sort`` (``cell_list.VARIANTS``), ``force_path`` "list" (stored full list) or
"cells" (no list: each force evaluation walks the cell stencil), ``reorder_every`` (reorder
atoms into cell order every that many builds; 0 = never).
"""
from __future__ import annotations

import math
import os

import numpy as np
from numba import cuda

from ...errors import MdgpuError, NotSupportedError
from ..base import Backend, ForceResult, Values, check_resolution, position_origin
from . import control as C
from . import prepared
from .cell_list import VARIANTS, CellList
from .. import box_change as box_change_host
from .box_change import REGRID
from .box_extent import face_codes
from . import grid as G
from .grid import SAFETY as GRID_SAFETY, DeviceGrid
from .groups import GROUP_ROWS, QUANTITY, DevCompDeviceOps, Fix14DeviceOps, program_kernel
from .indent import IndentDeviceOps
from .langevin_ext import LangevinDeviceOps
from .region_wall import RegionWallDeviceOps
from .kernels import Kernels
from .origin import shift3_kernel
from ...wall_stochastic_math import ERROR
from .precision import BLOCK, PRECISION, blocks
from . import records as R
from .records import GeomRecord
from .reduce import REDUCE_BLOCKS
from .regrid import CLAMPED, GRID_CHANGES

FORCE_PATHS = ("list", "cells")
# A changing box (barostat, fix deform) is re-gridded on the device at every list build
# (regrid.py): cells exactly >= the list cutoff from the box as it is then, so no headroom
# (the former GROW = 1.15 longer cells) is needed for correctness. What stays fixed between
# host syncs is sized here: the cell arrays hold the cells of the box grown by CAP_GROW per
# periodic side (a growing box past it keeps coarser cells, correct, until the host enlarges
# the arrays at the next sync: 1.5 covers an equilibration from a lattice start many times
# over, and at liquid densities the cell arrays stay a few percent of the list's memory),
# and the image codes hold the stencil of the box shrunk to SHIFT_SHRINK of its lengths (1
# shift a side unless a length then falls below the cutoff; the host widens the codes at a
# sync that finds them short for a shrink to sqrt(SHIFT_SHRINK): ``_grid_short``).
CAP_GROW = 1.5
SHIFT_SHRINK = 0.5
SMAX_LIMIT = 7  # (2 smax + 1)^3 codes in the 12 image bits of a list entry
# auto: prepared launches (and graph segments) where the driver API is usable (a GPU; never
# the simulator), else numba. The default stays numba until device_check has passed on a GPU
# (the prepared and graph paths have not run on hardware yet); MDGPU_CUDA_LAUNCH overrides.
LAUNCH_PATHS = ("auto", "numba", "prepared")
DEFAULT_LAUNCH = "numba"
NEVER = C.NCTL - 1  # a control slot that stays 0: the gate of launches that must not run


class CUDABackend(DevCompDeviceOps, Fix14DeviceOps, IndentDeviceOps, RegionWallDeviceOps, LangevinDeviceOps,
                  Backend):
    name = "cuda"
    decides_rebuild_on_device = True
    remaps_velocity = True  # the wrap kernels apply fix deform remap v (cell_index.py)

    def __init__(self, precision="double", threads=None, sort="bucket_shared", force_path="list",
                 reorder_every=10, launch=None, check_read=False):
        super().__init__(precision, threads)
        if launch is None:
            launch = os.environ.get("MDGPU_CUDA_LAUNCH", DEFAULT_LAUNCH)
        if launch not in LAUNCH_PATHS:
            raise MdgpuError(f"unknown launch path {launch!r}; choose from {', '.join(LAUNCH_PATHS)}")
        self.launch_mode = launch
        # check yes: read MOVED on the host at each check step (3 launches a quiet step, one
        # small copy per check) instead of the device-gated rebuild (14 launches, no copy)
        self.check_read = bool(check_read)
        self._prepared = None
        self.launch_path, self.launch_fallback = "numba", None
        self._recording = None
        self.last_segments = None
        self.triclinic = False
        if sort not in VARIANTS:
            raise MdgpuError(f"unknown cell sort {sort!r}; choose from {', '.join(VARIANTS)}")
        if force_path not in FORCE_PATHS:
            raise MdgpuError(f"unknown force path {force_path!r}; choose from {', '.join(FORCE_PATHS)}")
        self.prec = PRECISION[precision]
        if launch == "prepared" or (launch == "auto" and prepared.enabled()):
            self._prepared = prepared.PreparedLaunches()
            self.launch_path = "prepared"
        self.k = Kernels(self.prec)
        self.sort = sort
        self.force_path = force_path
        self.reorder_every = int(reorder_every)
        self.launches = 0
        self.launch_log = None  # a list to record every launch in
        self._programs = {}
        self.list_growths = 0
        self.n = 0
        self.origin = np.zeros(3)
        # callables (gate, order) a build calls before its reorder, so that vectors kept beside
        # the state (a minimisation's: min_vectors.py) are permuted with the atoms
        self.reorder_followers = []

    # --- helpers ---------------------------------------------------------------------------
    def _launch(self, kernel, nblocks, *args):
        if self._recording is not None:  # graph capture: prepared, not launched
            rec = (kernel, nblocks, args) if self._prepared is None else self._prepared.get(kernel, nblocks, args)
            self._recording.append(rec)
            return
        if self._prepared is None:
            kernel[nblocks, BLOCK](*args)
        else:
            self._launch_prepared(kernel, nblocks, args)
        self.launches += 1
        if self.launch_log is not None:  # (kernel name, arguments) per launch, for the launch tests
            self.launch_log.append((kernel.py_func.__name__, len(args)))

    def _launch_prepared(self, kernel, nblocks, args):
        try:
            self._prepared.launch(kernel, nblocks, args)
        except Exception as e:
            if self.launch_mode == "prepared":
                raise
            # auto: numba's dispatcher from now on (it launches the same bytes, slower)
            self._prepared = None
            self.launch_path, self.launch_fallback = "numba", f"{type(e).__name__}: {e}"
            kernel[nblocks, BLOCK](*args)

    def _geom_record(self):
        """The pair / list kernels' geometry record (records.py), current with the grid and stride."""
        g = self.grid
        return self.geom.get(self.n, self.stride, g.bits, g.int_params(), g.smax, self.cap)

    def _new_grid(self, box):
        """(grid, cells per side the arrays hold) for the host box ``box``: cells at least the
        list cutoff (lamda cells of its lamda reach when triclinic). A changing box gets image
        codes for a shrink to SHIFT_SHRINK of its lengths (fewer when the atoms' index bits
        need them) and arrays for a growth by CAP_GROW (the device re-grids within both)."""
        per = box.image_periodic
        if self.triclinic:
            lo, L, cut, h = np.zeros(3), np.ones(3), box.lamda_cutoff(self.cutneigh_max), box.h
        else:
            lo, L, cut, h = box.lo, box.lengths, self.cutneigh_max, None
        smin = min(G.shift_need(L * SHIFT_SHRINK, cut, per), SMAX_LIMIT) if self.box_change else 0
        g = DeviceGrid(lo, L, cut, per, h=h, smax_min=smin)
        if self.n >= g.max_atoms() and smin:  # the shrink's image codes cost bits the atom index needs
            g = DeviceGrid(lo, L, cut, per, h=h)
        if self.n >= g.max_atoms():
            raise MdgpuError(f"{self.n} atoms exceed the {g.max_atoms()} a packed neighbour entry can address "
                             "with this box's image shifts")
        cap = G.capacity(L, cut, g.nc, CAP_GROW) if self.box_change else g.nc.copy()
        return g, cap

    def _vec(self, a, dtype):
        """Host (N, 3) -> device (3, N)."""
        h = np.ascontiguousarray(np.asarray(a).T, dtype=dtype)
        if h.shape[1] == 0:
            h = np.zeros((3, 1), dtype=dtype)
        return cuda.to_device(h)

    # --- the single-precision origin (origin.py) ------------------------------------------------
    @property
    def _shifted(self) -> bool:
        return bool(self.origin.any())

    def _rel(self, a):
        """Absolute host positions (or bounds) -> the device frame (float64 still)."""
        a = np.asarray(a, dtype=np.float64)
        return a - self.origin if self._shifted else a

    def _abs(self, a):
        """Device-frame host copies (float64) -> absolute."""
        return a + self.origin if self._shifted else a

    def _shift_sc(self, sc, slot, sign, weight=None):
        """sc[slot:slot+3] += sign * origin (times the weight's first value, e.g. a group mass)."""
        o = sign * self.origin
        w = weight if weight is not None else self._unit
        shift3_kernel()[1, 1](sc.data, int(slot), float(o[0]), float(o[1]), float(o[2]), w.data, 0)
        self.launches += 1

    # --- set-up ---------------------------------------------------------------------------
    def attach(self, state, tables, skin):
        if state.box.triclinic and not all(state.box.periodic):
            raise NotSupportedError("a triclinic box with non-periodic boundaries is not supported on the cuda "
                                    "backend yet")
        self.triclinic = state.box.triclinic
        check_resolution(state.box, skin, self.precision)
        self.origin = position_origin(state.box, self.precision)
        if self._shifted:
            self._unit = self.scalars([1.0])
            self._gmass = self.scalars([0.0])
        prec = self.prec
        S, P = prec.store, prec.pair
        n = state.natoms
        self.n = n
        self.tables = tables
        self.skin = skin
        self.half_skin = 0.5 * skin
        box = state.box
        self.cutneigh_max = tables.cut_max + skin
        # No images along z in 2-D; non-periodic dimensions keep the cells made here while
        # the box shrink-wraps (atoms beyond them land in the edge cells: see cell_index).
        # A barostat changes the box without a host round trip: the device re-grids at each
        # build (regrid.py) within the capacity and image codes made here (_new_grid).
        self.box_change = box_change_host.checks_box(box)
        self.regrids = 0  # host re-grids (capacity or image codes short at a sync)
        self.grid_changes = 0  # builds that changed the grid on the device (ctl[GRID_CHANGES] at the last sync)
        self._box = box  # fix deform's remap v group and rates are read from it at each build
        self._device_box = False  # no barostat has moved the device box past the host's yet
        self.grid, self.cap = g, cap = self._new_grid(box)
        if self.triclinic:  # cells in fractional coordinates, each as wide as the cutoff's reach
            self.h = cuda.to_device(box.h.astype(S))
            self.hinv = cuda.to_device(box.h_inv.astype(S))
        self.x = self._vec(self._rel(state.x), S)
        self.v = self._vec(state.v, S)
        self.f = cuda.to_device(np.zeros((3, max(n, 1)), dtype=prec.acc))
        self.image = self._vec(state.image, np.int32)
        nn = max(n, 1)
        self.types = cuda.to_device(np.ascontiguousarray(state.types, dtype=np.int32) if n else np.zeros(1, np.int32))
        self.ids = cuda.to_device(np.ascontiguousarray(state.ids, dtype=np.int64) if n else np.zeros(1, np.int64))
        self.mask = cuda.to_device(self._host_mask(state))
        self.mass = cuda.to_device(np.ascontiguousarray(state.mass, dtype=S))
        self.lo = cuda.to_device(self._rel(box.lo).astype(S))
        self.hi = cuda.to_device(self._rel(box.hi).astype(S))
        self.L = cuda.to_device(box.lengths.astype(S))
        self.size = cuda.to_device(g.size.astype(S))
        # Shrink-wrapping happens on the device at every build (box_extent); atoms beyond a
        # fixed face are removed on the host, so those boxes let the host decide rebuilds.
        self.handles_domain = not all(box.periodic)
        self.shrink = box.shrink_wrapped
        self.decides_rebuild_on_device = not box.has_fixed_face
        self.faces = cuda.to_device(face_codes(box.boundary))
        self.pad = cuda.to_device(np.asarray(box.pad).astype(S))
        self.min_lo = cuda.to_device(self._rel(box.min_lo).astype(S))
        self.min_hi = cuda.to_device(self._rel(box.min_hi).astype(S))
        self.shifts = cuda.to_device(g.shift_table(S))
        cutneigh = np.where(tables.cut > 0, tables.cut + skin, 0.0)
        self.cutneighsq = cuda.to_device(np.ascontiguousarray(cutneigh * cutneigh, dtype=S))
        # The style's coefficient table as one array, and its cutoffs, in the pair dtype.
        self.coef = (cuda.to_device(np.ascontiguousarray(tables.coeff, dtype=P)),
                     cuda.to_device(np.ascontiguousarray(tables.cutsq, dtype=P)))
        self.k.set_pair(tables.evaluate, tables.params)
        self.ctl = cuda.to_device(C.new_control())
        self.geom = GeomRecord(device_cells=self.box_change)
        self._ago_slot = self.ctl[C.AGO:C.AGO + 1]
        self.cell_of = cuda.device_array(nn, dtype=np.int32)
        self.xhold = cuda.to_device(np.zeros((3, nn), dtype=S))
        self.cells = CellList(self._launch, self.k, n, int(np.prod(cap)), self.sort)
        # First guess at the row length: 1.3x the expected full-list count at this density.
        rho = n / box.volume if n else 0.0
        self.stride = int(1.3 * rho * 4.0 / 3.0 * math.pi * self.cutneigh_max ** 3) + 16
        self._alloc_list()
        self.evatom = cuda.device_array((7, nn), dtype=prec.acc)
        self.partial = cuda.device_array((7, REDUCE_BLOCKS), dtype=prec.acc)
        self.sums = cuda.device_array((7, 1), dtype=prec.acc)
        self.ke_rows = cuda.device_array((1, nn), dtype=S)
        if self.reorder_every > 0:
            self.scratch = (cuda.device_array((3, nn), dtype=S), cuda.device_array((3, nn), dtype=S),
                            cuda.device_array((3, nn), dtype=np.int32), cuda.device_array(nn, dtype=np.int32),
                            cuda.device_array(nn, dtype=np.int64), cuda.device_array(nn, dtype=np.int32),
                            cuda.device_array(nn, dtype=np.int32))
        self._host_builds = 0
        self._sort_requested = False
        self._built = False
        self._ago = self._gated_ago = 0  # LAMMPS's ago, as the device's ctl[AGO]
        self._force_build = False  # a host request (request_build) for the next neighbor_step
        self._flip_watch = None  # a barostat's flip decided on the device (watch_flips), per run
        self._builds = 0  # ctl[BUILDS]: the reorder schedule counts every build
        self.gated = False
        self._schedule = "host"  # both agree after attach: ctl[AGO] = 0
        self.group_partials = cuda.device_array((GROUP_ROWS, REDUCE_BLOCKS), dtype=np.float64)
        self._fran = None
        self._rnd = None
        self._wall_inv = None
        self.box_hold = cuda.to_device(np.concatenate([self._rel(box.lo), self._rel(box.hi)]).astype(S))
        self.box_old = cuda.to_device(np.concatenate([np.zeros(6), g.nc.astype(np.float64)]))
        if self.triclinic:
            self.tri_old = cuda.to_device(np.zeros(9))
            self.corners_hold = cuda.to_device(box_change_host.corners(box).reshape(-1) - np.tile(self.origin, 8))

    def min_vectors(self, sim):
        """A minimisation's vectors on the device (Backend.min_vectors; min_vectors.py)."""
        from .min_vectors import DeviceMinVectors
        return DeviceMinVectors(self, sim)

    @staticmethod
    def _host_mask(state):
        m = getattr(state, "mask", None)
        if m is None or len(m) != state.natoms:
            m = np.ones(state.natoms, dtype=np.int32)
        return np.ascontiguousarray(m, dtype=np.int32) if state.natoms else np.ones(1, np.int32)

    def _alloc_list(self):
        nn = max(self.n, 1)
        self.nbr = cuda.device_array((self.stride, nn), dtype=np.int32) if self.force_path == "list" else None
        self.count = cuda.to_device(np.zeros(nn, dtype=np.int32))

    # --- neighbour builds -------------------------------------------------------------------
    def _enqueue_build(self, gate, reorder_gate):
        """The whole rebuild, every launch gated: wrap + cell index, cell sort, reorder,
        list, xhold."""
        n, k = self.n, self.k
        geom = self._geom_record()
        if self.shrink:
            self._launch(k.shrink_wrap, 1, self.ctl, gate, self.x, n, self.lo, self.hi, self.L, self.pad,
                         self.min_lo, self.min_hi, self.faces)
        if self.box_change:  # the grid of the box as it is now, on the device (regrid.py)
            self._launch(k.regrid_cells, 1, self.ctl, gate, geom, self.lo, self.hi, self.size, self.box_old,
                         self.hinv if self.triclinic else self.size, int(self.triclinic),
                         float(self.cutneigh_max * GRID_SAFETY))
        vremap = self._vremap_args()
        if self.triclinic:
            self._launch(k.wrap_and_index_tri, blocks(n), self.ctl, gate, self.x, self.image, n, self.lo, self.h,
                         self.hinv, geom, self.cell_of, *vremap)
        else:
            self._launch(k.wrap_and_index, blocks(n), self.ctl, gate, self.x, self.image, n, self.lo, self.hi,
                         self.L, self.size, geom, self.cell_of, *vremap)
        self.cells.run(self.ctl, gate, self.cell_of)
        if self.reorder_every > 0:
            for follow in self.reorder_followers:
                follow(reorder_gate, self.cells.cell_atoms)
            s = self.scratch
            self._launch(k.gather_atoms, blocks(n), self.ctl, reorder_gate, self.cells.cell_atoms, n, self.x, self.v,
                         self.image, self.types, self.ids, self.mask, self.cell_of, *s)
            self._launch(k.scatter_back, blocks(n), self.ctl, reorder_gate, n, *s, self.x, self.v, self.image,
                         self.types, self.ids, self.mask, self.cell_of, self.cells.cell_atoms)
        self._enqueue_list(gate)
        self._launch(k.save_positions, blocks(n), self.ctl, gate, self.x, n, self.xhold)
        if self.box_change:
            self._launch(k.save_box, 1, self.ctl, gate, self.lo, self.hi, self.box_hold)
            if self.triclinic:
                self._launch(k.save_corners, 1, self.ctl, gate, self.lo, self.h, self.corners_hold)
        self._built = True

    def _vremap_args(self):
        """(v, mask, group bit, h_rate x 6) for the wrap: fix deform remap v's velocity change
        at a crossing (State.wrap), from the host box as it is when the build is enqueued."""
        box = self._box
        bit = int(getattr(box, "vremap_bit", 0) or 0) if box.changing else 0
        rate = getattr(box, "h_rate", None) if bit else None
        S = self.prec.store
        rate = [S(0.0)] * 6 if rate is None else [S(r) for r in rate]
        return (self.v, self.mask, bit, *rate)

    def _enqueue_box_moved(self, half_skin):
        """MOVED from scratch by LAMMPS's trigger for a changing box (corners when triclinic)."""
        self._launch(self.k.fill_int, 1, self.ctl, C.ALWAYS, self.ctl[C.MOVED:C.MOVED + 1], 0, 1)
        if self.triclinic:
            self._launch(self.k.box_moved_tri, blocks(self.n), self.ctl, self.x, self.n, self.xhold, self.lo,
                         self.h, self.corners_hold, 2.0 * float(half_skin))
        else:
            self._launch(self.k.box_moved, blocks(self.n), self.ctl, self.x, self.n, self.xhold, self.lo,
                         self.hi, self.box_hold, 2.0 * float(half_skin))

    def _enqueue_list(self, gate):
        if self.force_path != "list":
            return
        c = self.cells
        geom = self._geom_record()  # (a changing box's cells and reach: regrid_cells at the build)
        self._launch(self.k.build_full_list, blocks(self.n), self.ctl, gate, self.x, self.types, self.cell_of,
                     geom, c.cell_start, c.cell_atoms, self.shifts, self.cutneighsq, self.nbr, self.count)

    def _enqueue_reach(self, gate, geom):
        """A changing box on the cells force path: between builds the stencil reach in the
        device's geometry record follows the box (box_change.stencil_reach) over the cells
        of the last build, after any upload of the host's record."""
        if self.box_change:
            self._launch(self.k.stencil_reach, 1, self.ctl, gate, geom, self.size,
                         self.hinv if self.triclinic else self.size, int(self.triclinic),
                         float(self.cutneigh_max * GRID_SAFETY))

    def _read_control(self):
        return self.ctl.copy_to_host()

    def _grow_if_overflowed(self, ctl_host):
        """Grow the list when a build reported a row longer than the stride; returns True
        when it grew (the caller rebuilds). Overflowed rows were computed from the cells in
        the meantime, so nothing was lost."""
        need = int(ctl_host[C.NEED])
        if self.force_path != "list" or need <= self.stride:
            return False
        self.stride = int(need * 1.2) + 8
        self._alloc_list()
        self.list_growths += 1
        # Clear NEED so that a later overflow is seen afresh.
        self._launch(self.k.fill_int, 1, self.ctl, C.ALWAYS, self.ctl[C.NEED:C.NEED + 1], 0, 1)
        return True

    def sort_atoms(self, state):
        """Reorder into cell order at the next host-driven build (the reorder needs the cell
        arrays that build makes; device-decided builds reorder every ``reorder_every``)."""
        self._sort_requested = self.reorder_every > 0

    def build_neighbors(self, state):
        self._host_builds += 1
        reorder = 1 if (self.reorder_every > 0 and self._host_builds % self.reorder_every == 0) else 0
        if self._sort_requested:
            reorder, self._sort_requested = 1, False
        self._launch(self.k.request_build, 1, self.ctl, reorder)
        self._builds += 1
        self._ago = self._gated_ago = 0
        self._enqueue_build(C.GATE_BUILD, C.GATE_REORDER)
        if self._grow_if_overflowed(self._read_control()):
            self._enqueue_list(C.ALWAYS)

    def neighbor_step(self, state, every, delay, check, half_skin):
        """LAMMPS's every/delay/check decision, scheduled on the host: the host keeps LAMMPS's
        ``ago`` (the same counter the device kept), so a step that cannot rebuild launches
        nothing. With check yes and ``check_read``, a step that may rebuild reads the MOVED
        flag (one small read-back) and enqueues the rebuild only when it is raised; without
        ``check_read`` (the default: no host<->device copy on a step that prints nothing) and
        under graph capture (``self.gated``), the decision stays on the device (``decide`` +
        the gated rebuild launches every step)."""
        if not self._built:
            self._force_build = False
            self.build_neighbors(state)
            return True
        forced, self._force_build = self._force_build, False
        if self.gated or (check and not self.check_read):
            self._set_schedule("device")
            return self._neighbor_step_gated(state, every, delay, check, half_skin, forced)
        self._set_schedule("host")
        self._ago += 1
        ago = self._ago
        if not forced and (ago < delay or ago % every != 0):
            return None
        dangerous = 0
        if check and not forced:
            if self.box_change:
                # LAMMPS's trigger shrinks with the box motion since the last build: recheck
                # here, after the fix's second remap (the fused check came before it)
                self._enqueue_box_moved(half_skin)
            h = self._read_control()
            if not h[C.FORCE_BUILD]:  # (a build request written into the block, as decide honours)
                if not h[C.MOVED]:
                    return None
                dangerous = int(ago == max(every, delay))
        self._builds += 1
        reorder = int(self.reorder_every > 0 and self._builds % self.reorder_every == 0)
        self._launch(self.k.open_build, 1, self.ctl, reorder, dangerous)
        self._ago = 0
        self._enqueue_flip(C.GATE_BUILD)
        self._enqueue_build(C.GATE_BUILD, C.GATE_REORDER)
        return None

    def _neighbor_step_gated(self, state, every, delay, check, half_skin, forced=False):
        """The decision on the device: ``decide`` opens the gate and every rebuild launch
        checks it. With check yes the host mirror of ago/builds cannot follow; it is reloaded
        from the device (``resync_schedule``) before the host schedules again. ``forced``: a
        host request goes in through the control block's FORCE_BUILD, which decide honours."""
        if self.box_change and check:
            self._enqueue_box_moved(half_skin)
        if forced:
            self._launch(self.k.fill_int, 1, self.ctl, C.ALWAYS, self.ctl[C.FORCE_BUILD:C.FORCE_BUILD + 1], 1, 1)
        self._launch(self.k.decide, 1, self.ctl, int(every), int(delay), int(bool(check)), self.reorder_every)
        self._gated_ago += 1
        if check or forced or (self._gated_ago >= delay and self._gated_ago % every == 0):
            self._enqueue_flip(C.GATE_BUILD)
            self._enqueue_build(C.GATE_BUILD, C.GATE_REORDER)
            if not check:
                self._gated_ago = 0
        return None

    def _set_schedule(self, mode):
        """Who keeps LAMMPS's ago: "host" (host-scheduled builds) or "device" (``decide``).
        Handing over costs one launch to the device (ctl[AGO] takes the host's ago) or one
        small read to the host (ago and the build count back from the control block)."""
        if mode == self._schedule:
            return
        if mode == "device":
            self._launch(self.k.fill_int, 1, self.ctl, C.ALWAYS, self._ago_slot, self._ago, 1)
            self._gated_ago = self._ago
        else:
            self.resync_schedule()
        self._schedule = mode

    def record_launches(self, enqueue):
        """The launches ``enqueue()`` makes, recorded instead of run (prepared launches where
        the driver path is on, else (kernel, blocks, args))."""
        self._recording = []
        try:
            enqueue()
            return self._recording
        finally:
            self._recording = None

    def segment_runner(self, sim, last_step, every, callback):
        """CUDA-graph run segments for this run (graphs.py), or None: every step in Python."""
        from . import graphs
        self.last_segments = graphs.GraphSegments.for_run(sim, last_step, every, callback,
                                                          require_driver=graphs.REQUIRE_DRIVER)
        return self.last_segments

    def resync_schedule(self):
        """Reload the host's ago / build count from the control block (after device-gated steps)."""
        h = self._read_control()
        self._ago, self._builds = int(h[C.AGO]), int(h[C.BUILDS])
        self._gated_ago = self._ago

    def count_lost(self, state) -> int:
        """Atoms now beyond a fixed face (one small read-back; called before host-driven builds)."""
        if self.n == 0:
            return 0
        self._launch(self.k.fill_int, 1, self.ctl, C.ALWAYS, self.ctl[C.LOST:C.LOST + 1], 0, 1)
        self._launch(self.k.count_beyond_fixed, blocks(self.n), self.ctl, self.x, self.n, self.lo, self.hi,
                     self.faces)
        return int(self._read_control()[C.LOST])

    def neighbor_stats(self):
        h = self._read_control()
        return int(h[C.BUILDS]), int(h[C.DANGEROUS])

    def moved_too_far(self, state, half_skin):
        if abs(half_skin - self.half_skin) > 1e-12 * max(1.0, self.half_skin):
            self.sync_to_host(state)
            xh = self._abs(self.xhold.copy_to_host()[:, :self.n].T.astype(np.float64))
            return bool((((state.x - xh) ** 2).sum(axis=1) > half_skin * half_skin).any())
        return bool(self._read_control()[C.MOVED])

    # --- forces and integration -------------------------------------------------------------
    def compute_forces(self, state, energy, virial, peratom=False):
        # The ev kernels leave the per-atom halves in evatom anyway; peratom only copies them
        # to the host, on the steps that demand them.
        ev = bool(energy or virial or peratom)
        n, k, c = self.n, self.k, self.cells
        geom = self._geom_record()
        cells = (self.cell_of, c.cell_start, c.cell_atoms)
        if self.force_path == "list":
            kern = k.pair_list_ev if ev else k.pair_list
            self._launch(kern, blocks(n), self.ctl, self.x, self.types, geom, self.nbr, self.count, self.shifts,
                         *self.coef, *cells, self.f, self.evatom)
        else:
            kern = k.pair_cells_ev if ev else k.pair_cells
            self._enqueue_reach(C.ALWAYS, geom)
            self._launch(kern, blocks(n), self.ctl, self.x, self.types, geom, self.shifts, *self.coef, *cells,
                         self.f, self.evatom)
        if not ev:
            # No read-back on force-only steps: finiteness is reported on the next energy step
            # (the device flag is sticky), not every step as the host backends do.
            return ForceResult(None, None)
        if virial and not energy:
            # a barostat's every-step demand: the sums stay on the device (virial_into);
            # the host copy is made only if someone reads ForceResult.virial
            nb = min(REDUCE_BLOCKS, blocks(self.n))
            self._launch(self.k.sum_rows, nb, self.evatom, 7, self.n, self.partial)
            self._launch(self.k.sum_rows, 1, self.partial, 7, nb, self.sums)
            return _DeviceVirial(self)
        sums = self._sum_rows(self.evatom, 7)
        finite = not bool(self._read_control()[C.NONFINITE])
        res = ForceResult(float(sums[0]) if energy else None, sums[1:7].astype(np.float64) if virial else None,
                          finite=finite)
        if peratom:
            rows = self.evatom.copy_to_host()[:, :n].astype(np.float64)
            res.eatom = np.ascontiguousarray(rows[0])
            res.vatom = np.ascontiguousarray(rows[1:7].T)
        return res

    def _sum_rows(self, rows, nrows):
        nb = min(REDUCE_BLOCKS, blocks(self.n))
        self._launch(self.k.sum_rows, nb, rows, nrows, self.n, self.partial)
        self._launch(self.k.sum_rows, 1, self.partial, nrows, nb, self.sums)
        return self.sums.copy_to_host()[:nrows, 0].astype(np.float64)

    def kinetic_energy(self) -> float:
        """0.5 sum m v^2, reduced on the device."""
        self._launch(self.k.kinetic_terms, blocks(self.n), self.v, self.types, self.mass, self.n, self.ke_rows)
        return 0.5 * float(self._sum_rows(self.ke_rows, 1)[0])

    def initial_integrate(self, state, dtv, dtf, bit=1):
        S = self.prec.store
        self._launch(self.k.initial_integrate, blocks(self.n), self.ctl, self.x, self.v, self.f, self.types,
                     self.mass, self.mask, int(bit), self.n, S(dtf), S(dtv), self.xhold,
                     S(self.half_skin * self.half_skin))

    def final_integrate(self, state, dtf, bit=1):
        self._launch(self.k.final_integrate, blocks(self.n), self.ctl, self.v, self.f, self.types, self.mass,
                     self.mask, int(bit), self.n, self.prec.store(dtf))

    # --- a thermostat's step folded into the integrate passes (fix nvt; integrate.py) ---------
    def scaled_initial_integrate(self, state, dtv, dtf, bit, sc, slot):
        """group_scale_v(sc[slot]) then initial_integrate, in one launch."""
        S = self.prec.store
        self._launch(self.k.scaled_initial_integrate, blocks(self.n), self.ctl, self.x, self.v, self.f, self.types,
                     self.mass, self.mask, int(bit), self.n, S(dtf), S(dtv), self.xhold,
                     S(self.half_skin * self.half_skin), sc.data, int(slot))

    def final_integrate_program(self, state, dtf, bit, sc, slot, program, a=0.0, b=0.0):
        """final_integrate, group_reduce(mvv) into sc[slot], scalar_program(program, sc, a, b):
        two launches (the sum's block partials come from the integrate pass)."""
        nb = blocks(self.n)
        part = getattr(self, "_mvv_partials", None)
        if part is None or part.shape[1] < nb:
            part = self._mvv_partials = cuda.device_array((1, nb), dtype=np.float64)
        self._launch(self.k.final_integrate_mvv, nb, self.ctl, self.v, self.f, self.types, self.mass, self.mask,
                     int(bit), self.n, self.prec.store(dtf), part)
        kern = self._programs.get(("reduce", program))
        if kern is None:
            from .reduce import reduce_program_kernel
            kern = self._programs[("reduce", program)] = cuda.jit(reduce_program_kernel(program))
        self._launch(kern, 1, part, nb, sc.data, int(slot), float(a), float(b))

    # --- group primitives (all on the device; see groups.py) ----------------------------------
    def scalars(self, values, dtype=np.float64):
        return Values(cuda.to_device(np.array(values, dtype=dtype)), download=lambda d: d.copy_to_host())

    def group_reduce(self, state, bit, quantity, sc, slot, center=-1):
        q, width = QUANTITY[quantity]
        unwrapped = quantity in ("mx", "angmom", "inertia")
        nb = min(REDUCE_BLOCKS, blocks(self.n))
        vec = self.f if quantity == "f" else self.v
        # single: positions are relative to the origin; a centre moves into that frame for the
        # sum and back after, and m x gets origin * (group mass) added
        about = self._shifted and center >= 0 and quantity in ("angmom", "inertia")
        if about:
            self._shift_sc(sc, center, -1.0)
        if self.triclinic and unwrapped:  # the unmap through h (tri_groups.py)
            self._launch(self.k.group_partial_tri, nb, q, width, self.x, vec, self.image, self.h, self.types,
                         self.mass, self.mask, int(bit), self.n, sc.data, int(center), self.group_partials)
        else:
            self._launch(self.k.group_partial, nb, q, width, self.x, vec, self.image, self.L, self.types,
                         self.mass, self.mask, int(bit), self.n, sc.data, int(center), self.group_partials)
        self._launch(self.k.group_final, 1, self.group_partials, width, nb, 1.0, sc.data, int(slot))
        if about:
            self._shift_sc(sc, center, 1.0)
        if self._shifted and quantity == "mx":
            self.group_reduce(state, bit, "mass", self._gmass, 0)
            self._shift_sc(sc, slot, 1.0, self._gmass)

    def scalar_program(self, program, sc, a=0.0, b=0.0):
        kern = self._programs.get(program)
        if kern is None:
            kern = self._programs[program] = cuda.jit(program_kernel(program))
        kern[1, 1](sc.data, float(a), float(b))
        self.launches += 1
        if self.launch_log is not None:
            self.launch_log.append(("scalar_program", 3))

    def group_scale_v(self, state, bit, sc, slot):
        self._launch(self.k.group_scale, blocks(self.n), self.v, self.mask, int(bit), self.n, sc.data, int(slot))

    def group_scale_v3(self, state, bit, sc, slot):
        self._launch(self.k.group_scale3, blocks(self.n), self.v, self.mask, int(bit), self.n, sc.data, int(slot))

    def box_dilate(self, state, bit, sc, slot, dims):
        g = self.grid
        self._device_box = True  # the host box lags the device's until the next sync
        if self._shifted:  # the fixed point into the device frame; the new lo, hi out of it
            self._shift_sc(sc, slot + 3, -1.0)
        self._launch(self.k.box_new, 1, self.ctl, self.lo, self.hi, self.L, self.size, self.box_old, sc.data,
                     int(slot), int(bool(dims[0])), int(bool(dims[1])), int(bool(dims[2])),
                     float(self.cutneigh_max * 1.000000001))
        self._launch(self.k.dilate_atoms, blocks(self.n), self.x, self.mask, int(bit), self.n, self.box_old,
                     self.lo, self.L)
        self._launch(self.k.update_shifts, blocks(g.ncodes), self.shifts, self.L, int(g.smax), int(g.base),
                     int(g.ncodes))
        if self._shifted:
            for off in (3, 6, 9):
                self._shift_sc(sc, slot + off, 1.0)

    def box_set(self, state, bit, lo, hi, tilt):
        if self.triclinic:
            self._box_set_tri(state, bit, lo, hi, tilt)
            return
        g = self.grid
        lo = [float(v) for v in lo]
        hi = [float(v) for v in hi]
        # the device holds the box in its frame (relative to the origin in single precision)
        dlo = [float(v) for v in self._rel(lo)]
        dhi = [float(v) for v in self._rel(hi)]
        self._launch(self.k.box_assign, 1, self.ctl, self.lo, self.hi, self.L, self.size, self.box_old, *dlo, *dhi,
                     float(self.cutneigh_max * 1.000000001))
        if bit:
            self._launch(self.k.dilate_atoms, blocks(self.n), self.x, self.mask, int(bit), self.n, self.box_old,
                         self.lo, self.L)
        self._launch(self.k.update_shifts, blocks(g.ncodes), self.shifts, self.L, int(g.smax), int(g.base),
                     int(g.ncodes))
        # the host box is the fix's (float64): the device copy follows it
        state.box.lo, state.box.hi = np.array(lo), np.array(hi)

    def _box_set_tri(self, state, bit, lo, hi, tilt):
        """box_set on a triclinic box: the new box is the fix's host data, so the old and new
        lo, h, h_inv go to the device as launch arguments (no copy); the image shifts follow h
        on the device. When the new tilt or lengths make the cells too narrow for the cutoff's
        reach, the host (which knows the box) makes a new grid and the lists are rebuilt."""
        box = state.box
        old_lo, old_inv = self._rel(box.lo), box.h_inv
        box.lo, box.hi = np.array(lo, dtype=np.float64), np.array(hi, dtype=np.float64)
        box.yz, box.xz, box.xy = float(tilt[0]), float(tilt[1]), float(tilt[2])
        new_lo, h, inv = self._rel(box.lo), box.h, box.h_inv
        dlo, dhi = self._rel(box.lo), self._rel(box.hi)
        self._launch(self.k.box_assign_tri, 1, self.lo, self.hi, self.L, self.h, self.hinv,
                     *(float(v) for v in (*dlo, *dhi, box.yz, box.xz, box.xy, *inv)))
        if bit:
            self._launch(self.k.remap_atoms_tri, blocks(self.n), self.x, self.mask, int(bit), self.n,
                         *(float(v) for v in (*old_lo, *old_inv, *new_lo, *h)))
        g = self.grid
        self._launch(self.k.update_shifts_tri, blocks(g.ncodes), self.shifts, self.h, int(g.smax), int(g.base),
                     int(g.ncodes))
        if self._built and self._grid_short(box):
            self._host_regrid(box)
            self._enqueue_build(C.ALWAYS, NEVER)  # cells and image codes changed: a full rebuild

    def box_flip(self, state, flips, tilt):
        """Backend.box_flip on the device: the host box takes the flipped tilts (the lengths
        stay) and the device's lo, hi, L, h, h_inv follow it as in ``_box_set_tri``; the image
        shifts follow h; flip_atoms_tri changes the image flags and remaps every atom into the
        new box (box_flip.py). A flip comes before a neighbour build (LAMMPS's pre_exchange):
        the fix's next_reneighbor makes the Simulation force it (``request_build``)."""
        if not self.triclinic:
            raise MdgpuError("a box flip needs a triclinic box")
        box = state.box
        box.yz, box.xz, box.xy = float(tilt[0]), float(tilt[1]), float(tilt[2])
        dlo, dhi, inv = self._rel(box.lo), self._rel(box.hi), box.h_inv
        self._launch(self.k.box_assign_tri, 1, self.lo, self.hi, self.L, self.h, self.hinv,
                     *(float(v) for v in (*dlo, *dhi, box.yz, box.xz, box.xy, *inv)))
        g = self.grid
        self._launch(self.k.update_shifts_tri, blocks(g.ncodes), self.shifts, self.h, int(g.smax), int(g.base),
                     int(g.ncodes))
        m, nf, p = (int(f) for f in flips)
        per = [int(bool(q)) for q in box.periodic]
        self._launch(self.k.flip_atoms_tri, blocks(self.n), self.x, self.image, self.n, m, nf, p, self.lo,
                     self.h, self.hinv, *per)
        if self._built and self._grid_short(box):
            self._host_regrid(box)  # the forced build that follows bins in the new grid

    def watch_flips(self, sc, slot):
        """FixNH::pre_exchange on the device (box_flip.nh_flip): at every neighbour build the
        schedule makes (not the extra full rebuilds of a re-grid or a list growth, which are
        no LAMMPS reneighbouring), the barostat's box sc[slot:slot+9] (lo, hi, yz xz xy) is
        checked and, past the threshold, flipped with the device box and the atoms. The
        host does not know which steps rebuild while the device decides them; the host box
        learns the flipped tilts at the next sync (sync_control reads h)."""
        if not self.triclinic:
            return
        self._flip_watch = (sc, int(slot), cuda.to_device(np.zeros(3, dtype=np.int32)))

    def _enqueue_flip(self, gate):
        """The watched barostat's flip before a scheduled build gated by ``gate``."""
        if self._flip_watch is None:
            return
        sc, slot, flips = self._flip_watch
        per = [int(bool(q)) for q in self._box.periodic]
        self._launch(self.k.nh_flip, 1, self.ctl, gate, sc.data, slot, self.h, self.hinv, flips, per[0], per[1])
        self._launch(self.k.flip_atoms_dev, blocks(self.n), self.ctl, gate, self.x, self.image, self.n, flips,
                     self.lo, self.h, self.hinv, *per)
        g = self.grid  # (the same shifts again when nothing flipped)
        self._launch(self.k.update_shifts_tri, blocks(g.ncodes), self.shifts, self.h, int(g.smax), int(g.base),
                     int(g.ncodes))

    def request_build(self):
        """LAMMPS's next_reneighbor reaching the device: the next ``neighbor_step`` builds,
        ahead of every/delay/check and without counting a dangerous build (Neighbor::decide)."""
        self._force_build = True

    def box_remap(self, state, bit, sc, slot):
        """FixNH::remap on a triclinic box, on the device: the box becomes lo, hi, (yz, xz,
        xy) = sc[slot:slot+9]; atoms of group ``bit`` keep their lamda coordinates; the image
        shifts follow h; the device re-grids at the next build (regrid.py). On an orthogonal
        box (fix deform with fix npt/nph) the tilts are ignored."""
        g = self.grid
        self._device_box = True  # the host box lags the device's until the next sync
        if not self.triclinic:
            self._box_take(bit, sc, slot)
            return
        if self._shifted:  # the new bounds into the device frame, and back after
            self._shift_sc(sc, slot, -1.0)
            self._shift_sc(sc, slot + 3, -1.0)
        self._launch(self.k.box_remap_tri, 1, self.lo, self.hi, self.L, self.h, self.hinv, self.tri_old, sc.data,
                     int(slot))
        if bit:
            self._launch(self.k.remap_atoms_tri_dev, blocks(self.n), self.x, self.mask, int(bit), self.n,
                         self.tri_old, self.lo, self.h)
        self._launch(self.k.update_shifts_tri, blocks(g.ncodes), self.shifts, self.h, int(g.smax), int(g.base),
                     int(g.ncodes))
        if self._shifted:
            self._shift_sc(sc, slot, 1.0)
            self._shift_sc(sc, slot + 3, 1.0)

    def _box_take(self, bit, sc, slot):
        g = self.grid
        if self._shifted:
            self._shift_sc(sc, slot, -1.0)
            self._shift_sc(sc, slot + 3, -1.0)
        self._launch(self.k.box_take, 1, self.lo, self.hi, self.L, self.size, self.box_old, sc.data, int(slot))
        if bit:
            self._launch(self.k.dilate_atoms, blocks(self.n), self.x, self.mask, int(bit), self.n, self.box_old,
                         self.lo, self.L)
        self._launch(self.k.update_shifts, blocks(g.ncodes), self.shifts, self.L, int(g.smax), int(g.base),
                     int(g.ncodes))
        if self._shifted:
            self._shift_sc(sc, slot, 1.0)
            self._shift_sc(sc, slot + 3, 1.0)

    def group_shear_v(self, state, bit, sc, slot, dthalf):
        self._launch(self.k.group_shear, blocks(self.n), self.v, self.mask, int(bit), self.n, sc.data, int(slot),
                     float(dthalf))

    def _smax_allowed(self) -> int:
        """The largest image shift whose codes leave the list entries enough bits for the atoms."""
        s = SMAX_LIMIT
        while s > 1 and self.n >= 1 << (31 - math.ceil(math.log2((2 * s + 1) ** 3))):
            s -= 1
        return s

    def _grid_short(self, box, clamped=False) -> bool:
        """A changing box needs what the device cannot re-grid into: more cells than the arrays
        hold (``clamped``: ctl[CLAMPED] read at a sync), or image codes too few for a shrink of
        the host box ``box`` to sqrt(SHIFT_SHRINK) of its lengths (where more are allowed)."""
        if not self.box_change:
            return False
        if clamped:
            return True
        if self.triclinic:
            L, cut = np.ones(3), box.lamda_cutoff(self.cutneigh_max)
        else:
            L, cut = np.asarray(box.lengths, dtype=np.float64), self.cutneigh_max
        # hysteresis: a sync widens the codes once the box could no longer shrink to
        # sqrt(SHIFT_SHRINK) (half the headroom, in log terms), not at every sync after a shrink
        need = min(G.shift_need(L * math.sqrt(SHIFT_SHRINK), cut, box.image_periodic), self._smax_allowed())
        return need > self.grid.smax

    def _host_regrid(self, box):
        """A new grid from the host box ``box`` (_new_grid) with its cell arrays, image-shift
        table, sizes and a full geometry-record upload; the caller rebuilds. Only where
        ``_grid_short`` says so: every other grid change happens on the device."""
        g, cap = self._new_grid(box)
        S = self.prec.store
        self.grid, self.cap = g, cap
        self.size.copy_to_device(g.size.astype(S))
        tab = g.shift_table(S)
        if tab.shape == self.shifts.shape:
            self.shifts.copy_to_device(tab)
        else:
            self.shifts = cuda.to_device(tab)
        if int(np.prod(cap)) != self.cells.ncells:
            self.cells = CellList(self._launch, self.k, self.n, int(np.prod(cap)), self.sort)
        self.box_old.copy_to_device(np.concatenate([np.zeros(6), g.nc.astype(np.float64)]))
        self.geom.reset()
        self._launch(self.k.fill_int, 1, self.ctl, C.ALWAYS, self.ctl[CLAMPED:CLAMPED + 1], 0, 1)
        self.regrids += 1

    # --- the streaming velocity of fix deform (compute temp/deform, fix nvt/sllod) ------------
    def _stream_args(self, box):
        """The streaming velocity's box (streaming.py): the device array of lo (device frame)
        and h_inv, filled from the host box (fix deform keeps it current there) or, once a
        barostat moved the box on the device (box_dilate, box_remap), from the device box,
        which the host's lags between syncs; then h_rate, h_ratelo (fix deform's host values)
        as float64 launch arguments."""
        hr = getattr(box, "h_rate", None)
        hl = getattr(box, "h_ratelo", None)
        hr = np.zeros(6) if hr is None else hr
        hl = np.zeros(3) if hl is None else hl
        if getattr(self, "_stream_geo", None) is None:
            self._stream_geo = cuda.device_array(9, dtype=np.float64)
        g = self._stream_geo
        if getattr(self, "_device_box", False):
            self._launch(self.k.stream_geo_box, 1, g, self.lo, self.L, self.hinv if self.triclinic else self.L,
                         int(bool(self.triclinic)))
        else:
            self._launch(self.k.stream_geo_args, 1, g, *(float(v) for v in (*self._rel(box.lo), *box.h_inv)))
        return (g, *(float(v) for v in (*hr, *hl)))

    def deform_thermal_into(self, state, bit, sc, slot, tensor=False):
        """sc[slot] = sum m |v - b|^2 over group ``bit`` (b the streaming velocity), or with
        ``tensor`` sc[slot:slot+6] = sum m u_a u_b (xx yy zz xy xz yz); on the device."""
        nb = min(REDUCE_BLOCKS, blocks(self.n))
        self._launch(self.k.deform_thermal_partial, nb, int(bool(tensor)), self.x, self.v, self.types, self.mass,
                     self.mask, int(bit), self.n, *self._stream_args(state.box), self.group_partials)
        self._launch(self.k.group_final, 1, self.group_partials, 6 if tensor else 1, nb, 1.0, sc.data, int(slot))

    def sllod_scale_v(self, state, bit, sc, slot, dthalf, psllod, h2):
        """fix nvt/sllod's velocity update with factor sc[slot] (FixNVTSllod::nh_v_temp);
        ``h2``: h_rate h_inv (h order), host float64."""
        self._launch(self.k.sllod_scale, blocks(self.n), self.x, self.v, self.mask, int(bit), self.n, sc.data,
                     int(slot), float(dthalf), int(bool(psllod)), *self._stream_args(state.box),
                     *(float(v) for v in h2))

    def deform_scale_v(self, state, cbit, bit, sc, slot):
        """v = b + sc[slot] (v - b), b the streaming velocity removed over group ``cbit`` and
        the factor applied over group ``bit`` (a thermostat through compute temp/deform)."""
        self._launch(self.k.deform_scale, blocks(self.n), self.x, self.v, self.mask, int(cbit), int(bit), self.n,
                     sc.data, int(slot), *self._stream_args(state.box))

    def _bias_out(self):
        if getattr(self, "_bias", None) is None or self._bias.shape[1] != max(self.n, 1):
            self._bias = cuda.device_array((3, max(self.n, 1)), dtype=np.float64)
        return self._bias

    def bias_streaming(self, state):
        """The (3, N) device buffer of every atom's streaming velocity (velocity units)."""
        out = self._bias_out()
        self._launch(self.k.bias_streaming, blocks(self.n), self.x, self.n, *self._stream_args(state.box), out)
        return out

    def bias_components(self, state, keep):
        """The (3, N) device buffer of v's components d with keep[d] (the others zero)."""
        out = self._bias_out()
        self._launch(self.k.bias_components, blocks(self.n), self.v, self.n, *(int(bool(k)) for k in keep), out)
        return out

    def bias_uniform(self, state, sc, slot):
        """The (3, N) device buffer with sc[slot:slot+3] for every atom."""
        out = self._bias_out()
        self._launch(self.k.bias_uniform, blocks(self.n), self.n, sc.data, int(slot), out)
        return out

    def virial_into(self, state, sc, slot):
        self._launch(self.k.virial_copy, 1, self.sums, sc.data, int(slot))

    def group_add(self, state, bit, which, sc, slot):
        self._launch(self.k.group_add, blocks(self.n), self.v if which == "v" else self.f, self.mask, int(bit),
                     self.n, sc.data, int(slot))

    def group_set(self, state, bit, which, dim, value):
        self._launch(self.k.group_set, blocks(self.n), self.v if which == "v" else self.f, self.mask, int(bit),
                     self.n, int(dim), self.prec.store(value))

    def group_reflect(self, state, bit, dim, hi, coord):
        self._launch(self.k.group_reflect, blocks(self.n), self.x, self.v, self.mask, int(bit), self.n, int(dim),
                     int(bool(hi)), self.prec.store(coord - self.origin[dim]))

    def group_remove_rotation(self, state, bit, sc, slot):
        if self._shifted:
            self._shift_sc(sc, slot + 3, -1.0)
        if self.triclinic:
            self._launch(self.k.remove_rotation_tri, blocks(self.n), self.x, self.v, self.image, self.h, self.mask,
                         int(bit), self.n, sc.data, int(slot))
        else:
            self._launch(self.k.group_remove_rotation, blocks(self.n), self.x, self.v, self.image, self.L,
                         self.mask, int(bit), self.n, sc.data, int(slot))
        if self._shifted:
            self._shift_sc(sc, slot + 3, 1.0)

    def group_langevin(self, state, bit, rng, slots, nslots, gfactor1, gfactor2, tsqrt, zero, bias=None):
        if self._rnd is None or self._rnd.shape[0] < 3 * max(nslots, 1):
            self._rnd = cuda.device_array(3 * max(nslots, 1), dtype=np.float64)
        if self._fran is None:
            self._fran = cuda.device_array((3, max(self.n, 1)), dtype=np.float64)
            self._fran_sum = cuda.device_array(3, dtype=np.float64)
        self._launch(self.k.ranmars_draw, 1, rng.data, self._rnd, 3 * nslots)
        if bias is None:
            self._launch(self.k.langevin_forces, blocks(self.n), self.v, self.f, self.types, self.ids, self.n,
                         slots.data, self._rnd, gfactor1.data, gfactor2.data, float(tsqrt), self._fran)
        else:
            self._launch(self.k.langevin_bias_forces, blocks(self.n), self.v, self.f, self.types, self.ids,
                         self.n, slots.data, self._rnd, gfactor1.data, gfactor2.data, float(tsqrt), self._fran,
                         bias)
        if zero and nslots:
            nb = min(REDUCE_BLOCKS, blocks(self.n))
            self._launch(self.k.rows_partial, nb, self._fran, 3, self.n, self.group_partials)
            self._launch(self.k.group_final, 1, self.group_partials, 3, nb, -1.0 / nslots, self._fran_sum, 0)
            self._launch(self.k.group_add, blocks(self.n), self.f, self.mask, int(bit), self.n, self._fran_sum, 0)

    def group_reflect_stochastic(self, state, slots, nslots, rng, mass, wall):
        """One fix wall/reflect/stochastic wall (stochastic_wall.py); returns its error code,
        read back at once so that a run stops at the step LAMMPS stops (8 bytes a wall)."""
        style, dim, side, p = wall
        if self._wall_inv is None or self._wall_inv.shape[0] < max(nslots, 1):
            self._wall_inv = cuda.device_array(max(nslots, 1), dtype=np.int32)
        self._launch(self.k.slot_inverse, blocks(self.n), self.ids, slots.data, self.n, self._wall_inv)
        self._launch(self.k.reflect_serial, 1, self.x, self.v, self.types, mass.data, self._wall_inv, int(nslots),
                     rng.data, int(style), int(dim), int(side), p.data, float(self.origin[dim]))
        return int(rng.data[ERROR:ERROR + 1].copy_to_host()[0])

    # --- host views -------------------------------------------------------------------------
    def sync_control(self, state):
        """What an output step needs from the device besides the numbers it prints: list
        growth, the box check and the host box (a barostat or shrink-wrap moves it); no
        per-atom copy (``sync_to_host`` makes those)."""
        if self.n == 0:
            return
        if self._built and self._grow_if_overflowed(self._read_control()):
            # A complete rebuild before the copy (so host and device positions agree), not
            # counted as a scheduled build: the every/delay schedule is kept.
            self._enqueue_build(C.ALWAYS, NEVER)
        clamped = False
        if self.box_change:
            h = self._read_control()
            if int(h[REGRID]):
                raise MdgpuError("the box shrank by more than the cell grid's image shifts allow between two host "
                                 "syncs: print thermo more often or split the run")
            clamped = bool(h[CLAMPED])
            self.grid_changes = int(h[GRID_CHANGES])
        if self.shrink or self.box_change:
            state.box.lo = self._abs(self.lo.copy_to_host().astype(np.float64))
            state.box.hi = self._abs(self.hi.copy_to_host().astype(np.float64))
        if self.box_change and self._built:  # the host's grid mirror takes what the device chose
            rec = self.geom.data.copy_to_host()
            self.grid.follow(rec[R.NCX:R.NCZ + 1], rec[R.RX:R.RZ + 1],
                             None if self.triclinic else state.box.lengths)
        if self.box_change and self.triclinic:  # a barostat's tilts live on the device
            h = self.h.copy_to_host().astype(np.float64)
            state.box.yz, state.box.xz, state.box.xy = float(h[3]), float(h[4]), float(h[5])
        if self._built and self._grid_short(state.box, clamped):
            # the arrays or image codes, not the grid itself, fall short: a new grid (and a
            # full rebuild) now, on the host
            self._host_regrid(state.box)
            self._enqueue_build(C.ALWAYS, NEVER)

    def sync_to_host(self, state):
        if self.n == 0:
            return
        self.sync_control(state)
        n = self.n
        state.x = self._abs(np.ascontiguousarray(self.x.copy_to_host()[:, :n].T, dtype=np.float64))
        state.v = np.ascontiguousarray(self.v.copy_to_host()[:, :n].T, dtype=np.float64)
        state.f = np.ascontiguousarray(self.f.copy_to_host()[:, :n].T, dtype=np.float64)
        state.image = np.ascontiguousarray(self.image.copy_to_host()[:, :n].T, dtype=np.int32)
        state.types = self.types.copy_to_host()[:n].astype(np.int32)
        ids = self.ids.copy_to_host()[:n].astype(np.int64)
        state.follow_ids(ids)  # host-only custom properties take the device's reorder
        state.ids = ids
        state.mask = self.mask.copy_to_host()[:n].astype(np.int32)

    def sync_from_host(self, state):
        """Upload what host-side fixes may change (positions, velocities, forces, flags) in the
        current storage order; the cell and list arrays stay valid as long as positions are
        those last synced (host fixes change v and f, not x)."""
        if self.n == 0:
            return
        S = self.prec.store
        self.x.copy_to_device(np.ascontiguousarray(self._rel(state.x).T, dtype=S))
        self.v.copy_to_device(np.ascontiguousarray(state.v.T, dtype=S))
        self.f.copy_to_device(np.ascontiguousarray(state.f.T, dtype=self.prec.acc))
        self.image.copy_to_device(np.ascontiguousarray(state.image.T, dtype=np.int32))
        self.types.copy_to_device(np.ascontiguousarray(state.types, dtype=np.int32))
        self.ids.copy_to_device(np.ascontiguousarray(state.ids, dtype=np.int64))
        self.mask.copy_to_device(self._host_mask(state))

    def closest_pair(self, state):
        self.sync_to_host(state)  # storage order may have changed (reorder): host ids follow
        n = self.n
        if n == 0:
            return np.inf, -1, -1
        best = cuda.device_array(n, dtype=self.prec.store)
        bj = cuda.device_array(n, dtype=np.int32)
        c = self.cells
        self._launch(self.k.closest_pair, blocks(n), self.x, self.types, self.cell_of, self._geom_record(),
                     c.cell_start, c.cell_atoms, self.shifts, self.cutneighsq, best, bj)
        b, j = best.copy_to_host(), bj.copy_to_host()
        has = j >= 0
        if not has.any():
            return np.inf, -1, -1
        i = int(np.flatnonzero(has)[np.argmin(b[has])])
        return float(b[i]), i, int(j[i])

    # --- statistics ---------------------------------------------------------------------------
    def neighbor_count(self):
        """Pairs within the list cutoff counted once (half of the full list's entries), the
        number LAMMPS reports for its half lists."""
        if self.force_path != "list" or self.n == 0:
            return 0
        return int(self.count.copy_to_host()[:self.n].sum()) // 2


class _DeviceVirial(ForceResult):
    """ForceResult of a virial-only evaluation whose sums are still on the device."""

    def __init__(self, backend):
        self._backend = backend
        self._w = None
        self.energy, self.finite, self.eatom, self.vatom = None, True, None, None

    @property
    def virial(self):
        if self._w is None:
            self._w = self._backend.sums.copy_to_host()[1:7, 0].astype(np.float64)
        return self._w
