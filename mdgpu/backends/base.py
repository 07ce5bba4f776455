"""The interface every backend implements.

A backend owns the numerical kernels and, for device backends, device copies of the state.
The Simulation calls, per step: ``initial_integrate``, maybe ``build_neighbors``,
``compute_forces(energy, virial)``, ``final_integrate``; and ``sync_to_host`` before output.
Energies are pair energies summed over atoms (not normalised); the virial is the 6-vector
(xx, yy, zz, xy, xz, yz) of W = sum_pairs r_ij f_ij, in the unit style of the run.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import MdgpuError

PRECISIONS = ("double", "mixed", "single")

# Positions must resolve this fraction of the neighbour skin: coarser spacing would let the
# half-skin displacement check and the separations of the pair math err by a visible amount.
RESOLUTION_OF_SKIN = 1.0e-3


def position_origin(box, precision: str) -> np.ndarray:
    """The point (distance, float64) that float32 positions are stored relative to: the
    box's lower corner in single precision, so the spacing of the stored numbers depends on
    the box's size and not on where it sits (a box at x = 1e6 would otherwise hold
    positions 0.0625 apart). Zero in double and mixed, whose positions are float64 and
    absolute, so their numbers stay bit for bit what they were."""
    if precision == "single":
        return np.array(box.lo, dtype=np.float64)
    return np.zeros(3)


def check_resolution(box, skin: float, precision: str) -> None:
    """Refuse a run whose stored positions cannot resolve RESOLUTION_OF_SKIN of the skin:
    float32 relative to the box's lower corner (single) or float64 absolute (double, mixed).
    The spacing is that of the largest stored magnitude an atom of the box can have (a
    triclinic box's tilts included)."""
    lo, hi = (np.asarray(b, dtype=np.float64) for b in box.bounds)
    if precision == "single":
        extent = float(np.max(hi - lo))
        eps, what = float(np.finfo(np.float32).eps), "float32 positions relative to the box"
    else:
        extent = float(np.max(np.maximum(np.abs(lo), np.abs(hi))))
        eps, what = float(np.finfo(np.float64).eps), "float64 positions"
    spacing = eps * extent
    need = RESOLUTION_OF_SKIN * float(skin)
    if skin > 0 and spacing > need:
        hint = "; use --precision mixed or double" if precision == "single" else ""
        raise MdgpuError(f"precision {precision} cannot hold this box: {what} are {spacing:.3g} apart at "
                         f"{extent:.6g}, more than {RESOLUTION_OF_SKIN:g} of the neighbour skin {skin:g}{hint}")


@dataclass
class ForceResult:
    energy: float | None
    virial: np.ndarray | None
    # False when a position or force of this evaluation is not finite (checked every step).
    finite: bool = True
    # Per-atom pair energy (N) and virial (N x 6), storage order, host arrays: only when the
    # evaluation was asked for them (compute_forces(..., peratom=True)).
    eatom: np.ndarray | None = None
    vatom: np.ndarray | None = None


class Values:
    """A small array a fix keeps on the backend between steps: chain scalars, random-generator
    state, per-type or per-id tables. ``data`` is what the backend's primitives read and write
    (the host array itself on host backends, a device array on cuda); ``values()`` is a host
    copy (a device-to-host transfer on cuda: call it on output steps and at set-up only).
    Copies and pickles carry the values, not the device memory, so fixes can be checkpointed."""

    def __init__(self, data, download=None):
        self.data = data
        self._download = download

    @property
    def on_host(self) -> bool:
        return self._download is None

    def values(self) -> np.ndarray:
        return self.data if self._download is None else self._download(self.data)

    def __deepcopy__(self, memo):
        return Values(np.array(self.values(), copy=True))

    def __getstate__(self):
        return {"data": np.array(self.values(), copy=True), "_download": None}


class Backend:
    name = "base"
    #: bytes a run may use at most (``--max-memory``); None: what the system has available
    max_memory = None

    def __init__(self, precision: str = "double", threads: int | None = None):
        if precision not in PRECISIONS:
            raise ValueError(f"unknown precision {precision!r}; choose from {', '.join(PRECISIONS)}")
        self.precision = precision
        self.threads = threads

    # --- set-up -------------------------------------------------------------------------
    def memory_bytes(self, state) -> int:
        """Bytes held now by the state's per-atom arrays and this backend's arrays (neighbour
        lists, cells, ghosts, device copies), for the log's memory line."""
        from ..memory import array_bytes
        return array_bytes(state, self)

    def attach(self, state, tables, skin: float) -> None:
        """Prepare for a run: pair tables (PairTables of the pair style) and neighbour skin (distance)."""
        raise NotImplementedError

    # --- per step -------------------------------------------------------------------------
    def build_neighbors(self, state) -> None:
        """Wrap atoms into the periodic box (updating image flags), then rebuild neighbour
        data. Device backends do both on the device; the host copy is not touched."""
        raise NotImplementedError

    def compute_forces(self, state, energy: bool, virial: bool, peratom: bool = False) -> ForceResult:
        """Pair forces into the state; the energy and virial sums when asked. ``peratom``:
        also ForceResult.eatom (N) and .vatom (N x 6, xx yy zz xy xz yz), storage order, host
        arrays: half of each pair's energy and of r_ij f_ij to each atom, ghosts folded onto
        their owners, no tail correction (LAMMPS's eatom/vatom)."""
        raise NotImplementedError

    def initial_integrate(self, state, dtv: float, dtf: float, bit: int = 1) -> None:
        """Velocity-Verlet first half for atoms whose mask has ``bit`` (1 = group all):
        v += dtf f / m, x += dtv v. ``dtf`` = dt/2 * ftm2v of the unit style (LAMMPS's)."""
        raise NotImplementedError

    def final_integrate(self, state, dtf: float, bit: int = 1) -> None:
        raise NotImplementedError

    def moved_too_far(self, state, half_skin: float) -> bool:
        """True when an atom moved more than ``half_skin`` since the last build."""
        raise NotImplementedError

    def sort_atoms(self, state) -> None:
        """Reorder atom storage for locality (spatial sort); a no-op where it does not help."""

    # --- optional: the box on the device ---------------------------------------------------
    #: True when the backend shrink-wraps the box at its own builds (the cuda backend with a
    #: non-periodic face); it then reports atoms beyond fixed faces with :meth:`count_lost`.
    handles_domain = False

    def count_lost(self, state) -> int:
        """Atoms beyond a fixed face since the last build (backends with ``handles_domain``)."""
        raise NotImplementedError

    # --- optional: neighbour decision on the device ------------------------------------------
    #: True when :meth:`neighbor_step` keeps the rebuild decision on the device (no read-back).
    decides_rebuild_on_device = False

    def neighbor_step(self, state, every: int, delay: int, check: bool, half_skin: float):
        """The step's neighbour decision (LAMMPS's every/delay/check, ``ago`` kept by the backend)
        and, when due, the rebuild, in one call after ``initial_integrate``. Returns None when
        the decision stayed on the device; the counts are then read with :meth:`neighbor_stats`
        on output steps. Only backends with ``decides_rebuild_on_device`` implement it."""
        raise NotImplementedError

    def neighbor_stats(self) -> tuple[int, int]:
        """(builds, dangerous builds) since ``attach``, the set-up build included."""
        raise NotImplementedError

    def closest_pair(self, state):
        """(r^2, i, j) of the closest pair within the list cutoff, storage indices; i = -1 if none."""
        raise NotImplementedError

    def sync_to_host(self, state) -> None:
        """Copy device state into the host arrays (no-op for host backends)."""

    def sync_from_host(self, state) -> None:
        """Copy host arrays changed by host-side fixes back to the device (no-op for host
        backends). The Simulation calls it after fixes other than nve touched the state."""

    # --- group primitives (fixes and computes use these, never state.x/v/f directly) ---------
    # Every primitive acts on the atoms whose mask has ``bit``. Scalars live in a float64
    # Values made by :meth:`scalars`; on cuda all of them stay on the device (no transfer).
    #: (name, width) of the quantities :meth:`group_reduce` sums, LAMMPS's group.cpp ones:
    #: count, total mass, sum m v.v, momentum, sum m x_unwrapped, angular momentum and inertia
    #: (xx, yy, zz, xy, yz, xz) about the point held at ``center``; "f": the force sum (fix aveforce);
    #: "ke_tensor": sum m (v - c)_a (v - c)_b (xx yy zz xy xz yz; c at ``center``, a velocity, or 0);
    #: "mvv6": sum m v_a v_b in the same order (the barostat's kinetic tensor).
    QUANTITIES = {"count": 1, "mass": 1, "mvv": 1, "mv": 3, "mx": 3, "angmom": 3, "inertia": 6, "f": 3,
                  "ke_tensor": 6, "mvv6": 6}

    def scalars(self, values, dtype=np.float64) -> Values:
        """A backend-resident copy of ``values`` (uploaded once)."""
        return Values(np.array(values, dtype=dtype))

    def group_reduce(self, state, bit, quantity, sc, slot, center=-1) -> None:
        """sc[slot:slot + width] = the group sum of ``quantity`` (see QUANTITIES); ``center``:
        slot of the reference point (3 values) for angmom and inertia."""
        raise NotImplementedError

    def scalar_program(self, program, sc, a=0.0, b=0.0) -> None:
        """Run ``program(s, a, b)``, a plain Python function over the float64 array ``s`` (no
        calls except math), on ``sc``: host backends call it (jitted on cpu), cuda runs it as a
        one-thread kernel, so per-step scalar updates never leave the device."""
        raise NotImplementedError

    def group_scale_v(self, state, bit, sc, slot) -> None:
        """v *= sc[slot]."""
        raise NotImplementedError

    def group_scale_v3(self, state, bit, sc, slot) -> None:
        """v[:, d] *= sc[slot + d] per dimension (the barostat's velocity factors)."""
        raise NotImplementedError

    # --- box change (barostats; see backends/box_change.py) -------------------------------------
    #: True where the wrap at a neighbour build applies fix deform remap v (State.wrap)
    remaps_velocity = True
    def box_dilate(self, state, bit, sc, slot, dims) -> None:
        """Dilate the orthogonal box about a fixed point: for each dimension d with dims[d],
        lo/hi = (lo/hi - p_d) f_d + p_d with f = sc[slot:slot+3], p = sc[slot+3:slot+6]; atoms
        of group ``bit`` keep their fractional (lamda) coordinates, x -> h_new h_old^-1 (x -
        lo_old) + lo_new in every dimension, as LAMMPS's x2lamda/lamda2x. The new lo and hi
        are written to sc[slot+6:slot+9] and sc[slot+9:slot+12]. The next neighbour build bins
        in the new box; ghost/image shifts follow the new lengths at once."""
        raise NotImplementedError

    def box_set(self, state, bit, lo, hi, tilt) -> None:
        """Give the box new bounds ``lo``, ``hi`` (3 each) and tilts ``tilt`` = (yz, xz, xy)
        (host float64 values, distance units: fix deform); atoms of group ``bit`` (0: none)
        keep their lamda coordinates, x -> lamda in the old box -> x in the new one, as
        LAMMPS's x2lamda / lamda2x. The next neighbour build bins in the new box; ghost and
        image shifts follow it at once."""
        raise NotImplementedError

    def box_flip(self, state, flips, tilt) -> None:
        """LAMMPS's box flip, before a neighbour build: the tilts become ``tilt`` = (yz, xz,
        xy) (host float64, distance units; the lengths stay), the image flags follow
        ``flips`` = (flipxy, flipxz, flipyz) (Domain::image_flip: the unwrapped positions do
        not change) and every atom is remapped into the new box through lamda coordinates
        (Domain::remap); velocities are untouched. Backends without it refuse the flip."""
        raise NotImplementedError

    def virial_into(self, state, sc, slot) -> None:
        """sc[slot:slot+6] = the pair virial (xx yy zz xy xz yz) of the last force evaluation,
        which must have computed it; on cuda a device-to-device copy."""
        raise NotImplementedError

    def group_add(self, state, bit, which, sc, slot) -> None:
        """``which`` ("v" or "f") += sc[slot:slot + 3]."""
        raise NotImplementedError

    def group_set(self, state, bit, which, dim, value) -> None:
        """Component ``dim`` of ``which`` ("v" or "f") = value."""
        raise NotImplementedError

    def group_reflect(self, state, bit, dim, hi, coord) -> None:
        """Mirror component ``dim`` of x about the plane at ``coord`` (distance) for atoms past
        it (x > coord when ``hi``, x < coord otherwise) and flip that component of v."""
        raise NotImplementedError

    def group_remove_rotation(self, state, bit, sc, slot) -> None:
        """v -= omega x (x_unwrapped - xcm), omega = sc[slot:slot+3], xcm = sc[slot+3:slot+6]."""
        raise NotImplementedError

    def group_langevin(self, state, bit, rng, slots, nslots, gfactor1, gfactor2, tsqrt, zero, bias=None) -> None:
        """LAMMPS's fix langevin force: f += gfactor1[type] v + gfactor2[type] tsqrt (u - 0.5)
        per component, u drawn from the RanMars state ``rng`` (Values, RanMars.vector layout)
        3 per atom in stream order: ``slots`` (Values, int32) maps atom id -> stream slot
        (-1: not drawn), ``nslots`` slots in all. ``zero``: subtract the mean random force.
        ``bias``: a per-atom velocity bias (host N x 3, or the device buffer of
        bias_streaming / bias_components / bias_uniform): the drag acts on u = v - bias, a
        component with u == 0 gets no random force, and v is rewritten as u + bias."""
        raise NotImplementedError

    # fix langevin tally / gjf (LAMMPS's FixLangevin with tallyflag, gjfflag): per-id tables
    # ``tables`` = (lv, franprev, flangevin), Values float64 3 id + d; ``esc`` the tally scalars
    # (energy, last step's sum, the energy a query at the run's first step resets to, the
    # set-up's sum).
    def group_langevin_gjf_setup(self, state, bit, lv, dtf, gjfa, gjfsib, after) -> None:
        """gjf set-up around the first post_force: before, v = (v - dtf/m f) / (gjfa
        gjfsib^2); ``after``: v += dtf/m f, lv[id] = v (dtf = ftm2v dt / 2)."""
        raise NotImplementedError

    def group_langevin_gjf_start(self, state, bit, lv, gjfa) -> None:
        """gjf's initial_integrate (before fix nve's): f /= gjfa, v = lv[id]."""
        raise NotImplementedError

    def group_langevin_ext(self, state, bit, rng, slots, nslots, gfactor1, gfactor2, tsqrt, zero, gjf, tables,
                           keep_flangevin, bias=None) -> None:
        """group_langevin's force with gjf = (gjfa, gjfsib) (RanMars gaussians, the GJF force
        and lv, franprev updates) or gjf None (uniforms, plain force); ``keep_flangevin``:
        the thermostat force into tables[2] (mean removed with ``zero``). ``bias`` (gjf None
        only): as group_langevin's, the kept force being the biased drag plus masked kick."""
        raise NotImplementedError

    def group_langevin_end(self, state, bit, tables, esc, tally, gjf, vfull, dt, dtf, t_period, mode) -> None:
        """``tally``: esc[1] = sum flangevin . v (lv with gjf), esc[0] += esc[1] dt (mode
        "reset": esc[2] + esc[1] dt; "setup": esc[3] = the sum, esc[2] = +-esc[3] dt / 2
        only); gjf (mode "step"/"reset"): v = lv (vhalf) or the vfull estimate, lv = the
        old v. dtf = ftm2v dt / 2."""
        raise NotImplementedError

    # --- minimisation ------------------------------------------------------------------------
    def min_vectors(self, sim):
        """The per-atom vectors of one minimisation of ``sim`` and their algebra (copies,
        linear combinations, reductions to host scalars, the rebuild check), kept where this
        backend keeps the state: host numpy arrays here (host_min_vectors.py), device
        arrays on cuda."""
        from .host_min_vectors import HostMinVectors
        return HostMinVectors(sim)

    # --- statistics ---------------------------------------------------------------------
    def neighbor_count(self) -> int:
        return 0

    def ghost_count(self) -> int:
        return 0

    @property
    def nthreads(self) -> int:
        return 1


def has_box_flip(backend) -> bool:
    """Whether ``backend`` implements :meth:`Backend.box_flip` (fixes refuse a flip otherwise)."""
    return type(backend).box_flip is not Backend.box_flip
