"""Memory estimates made before allocating, and the refusal when they exceed the limit.

Every figure is bytes. The estimates follow the arrays the backends really allocate (state
per-atom arrays, ghosts, the cell grid, neighbour rows, per-type tables) closely enough to
be within a factor 2 of the measured peak (validation/memory_estimate.py measures it); they
are meant to refuse an impossible run in milliseconds, not to account for every byte.

The limit is the smaller of the memory the system has available now (``MemAvailable`` of
/proc/meminfo, else sysconf's available pages) and the user's setting (``mdgpu run
--max-memory SIZE``, ``Simulation(..., max_memory=SIZE)``), kept on the backend as
``backend.max_memory`` so that it survives ``clear``.
"""
from __future__ import annotations

import math
import os
import re

import numpy as np

from .errors import MdgpuError

# Bytes per atom of State's arrays: x, v, f (3 float64 each), types (int32), ids (int64),
# image (3 int32), mask (int32).
STATE_PER_ATOM = 3 * 24 + 4 + 8 + 12 + 4
# Transient copies a build makes of every atom (State.wrapped: x and image).
WRAP_PER_ATOM = 24 + 12
# The cpu backend's arrays per local + ghost atom (xall, types_all, owner, cell_of,
# cell_atoms, and the cell-ordered gathers xs, ts, os, rank), each with Buffers' 25% headroom.
CPU_PER_ALL = (24 + 4 + 4 + 8 + 4 + 24 + 4 + 4 + 8) * 1.25
# Per ghost: its source index and image (kept), plus build_ghosts' per-dimension copies.
GHOST_PER_GHOST = 4 + 12 + 2 * (24 + 4 + 12)
# Per local atom besides the state: xhold, count, and one force buffer row per thread.
CPU_PER_LOCAL = (24 + 4) * 1.25
# Cell grid: counts (ncells + 1) and fill (ncells), int64, with headroom.
PER_CELL = 16 * 1.25
# Per-type tables of a pair style, (ntypes+1)^2 float64 each: what pair_coeff allocates
# (coefficients, cut, setflag) plus what a run's set-up adds (mixed copies, kernel columns,
# cutsq, the backend's copies and cutneighsq). 12 covers the lj styles' 2 coefficients and
# 4 kernel columns.
TYPE_TABLES = 12
# A lattice point while create_atoms works: the cell and fractional-coordinate arrays, the
# positions, basis index, the keep mask and the kept copies (measured about 190 B).
LATTICE_POINT = 200
# LAMMPS's MAXSMALLINT: the most neighbour bins it allows.
MAX_BINS = 2**31 - 1

_UNITS = {"": 1, "b": 1, "k": 1e3, "kb": 1e3, "m": 1e6, "mb": 1e6, "g": 1e9, "gb": 1e9, "t": 1e12, "tb": 1e12,
          "kib": 2**10, "mib": 2**20, "gib": 2**30, "tib": 2**40}


def parse_size(text) -> int:
    """Bytes of a size such as ``8G``, ``500MB``, ``1.5GiB`` or ``123456`` (decimal units
    k/M/G/T, binary KiB/MiB/GiB/TiB)."""
    if isinstance(text, (int, float)) and not isinstance(text, bool):
        value, unit = float(text), ""
    else:
        m = re.fullmatch(r"\s*([0-9]*\.?[0-9]+(?:[eE][+-]?[0-9]+)?)\s*([A-Za-z]*)\s*", str(text))
        if not m or m.group(2).lower() not in _UNITS:
            raise MdgpuError(f"invalid memory size {text!r} (examples: 8G, 500MB, 2GiB)")
        value, unit = float(m.group(1)), m.group(2).lower()
    nbytes = value * _UNITS[unit]
    if not (math.isfinite(nbytes) and nbytes > 0):
        raise MdgpuError(f"memory size must be positive, got {text!r}")
    return int(nbytes)


def fmt(nbytes: float) -> str:
    """A byte count for messages: ``1.23 GiB``."""
    if not math.isfinite(nbytes):
        return "an unbounded amount"
    for unit, size in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if nbytes >= size:
            return f"{nbytes / size:.3g} {unit}"
    return f"{int(nbytes)} B"


def system_available() -> int | None:
    """Memory the system can give now (bytes): MemAvailable, else free pages; None if unknown."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def limit(max_memory=None) -> tuple[float, str]:
    """(bytes, words for messages): the smaller of the available memory and ``max_memory``."""
    avail = system_available()
    if max_memory is not None and (avail is None or max_memory <= avail):
        return float(max_memory), f"the limit of {fmt(max_memory)} (--max-memory)"
    if avail is None:
        return math.inf, "the memory available"
    return float(avail), f"the {fmt(avail)} available"


def check(what: str, estimate: float, max_memory=None) -> None:
    """Refuse (MdgpuError, one line) when ``estimate`` bytes exceed the limit."""
    lim, words = limit(max_memory)
    if not estimate <= lim:  # also catches nan
        raise MdgpuError(f"{what} needs an estimated {fmt(estimate)} of memory, more than {words}")


def backend_limit(backend) -> int | None:
    return getattr(backend, "max_memory", None)


# --- the estimates -----------------------------------------------------------------------
def type_table_bytes(ntypes: int) -> float:
    """Per-type tables of a pair style and a run's set-up for ``ntypes`` atom types."""
    return TYPE_TABLES * 8.0 * (float(ntypes) + 1.0) ** 2


def lattice_bytes(npoints: float) -> float:
    """create_atoms on a lattice of ``npoints`` candidate points."""
    return LATTICE_POINT * float(npoints)


def ghost_factor(box, cutneigh: float) -> float:
    """Ghost atoms per local atom: the periodic images within ``cutneigh`` of the box, for a
    uniform density (the shell around the box over the box)."""
    reach = box.lamda_cutoff(cutneigh) if box.triclinic else cutneigh / np.asarray(box.lengths, dtype=np.float64)
    total = 1.0
    for d in range(3):
        if box.image_periodic[d]:
            total *= 1.0 + 2.0 * float(reach[d])
    return total - 1.0


def lammps_bins(box, cutneigh: float) -> float:
    """Neighbour bins as LAMMPS counts them (bin size half the list cutoff, one bin of
    stencil margin each side), in floats: the count may exceed any integer."""
    blo, bhi = box.bounds
    size = 0.5 * cutneigh
    total = 1.0
    for d in range(box.dimension):
        # np.floor: an infinite extent (a runaway atom in a shrink-wrapped box) counts inf bins
        total *= float(np.floor((float(bhi[d]) - float(blo[d])) / size)) + 3.0 if size > 0 else math.inf
    return total


def cell_count(box, cutneigh: float) -> float:
    """Cells of the cpu and cuda backends' grid: side at least half the list cutoff plus a
    margin of three cells each side (binned in fractional coordinates for a tilted box)."""
    if box.triclinic:
        reach = box.lamda_cutoff(cutneigh)
        nc = [max(1.0, float(np.floor(2.0 / r))) if r > 0 else math.inf for r in reach]
    else:
        L = np.asarray(box.lengths, dtype=np.float64)
        nc = [max(1.0, float(np.floor(L[d] / (0.5 * cutneigh)))) if cutneigh > 0 else math.inf for d in range(3)]
    total = 1.0
    for v in nc:
        total *= v + 6.0
    return total


def half_neighbors(natoms: int, volume: float, cutneigh: float) -> float:
    """Mean half-list neighbours per atom at uniform density (pairs within ``cutneigh`` / N)."""
    rho = natoms / volume if volume > 0 else 0.0
    return 0.5 * rho * 4.0 / 3.0 * math.pi * cutneigh**3


def run_bytes(backend_name: str, precision: str, natoms: int, ntypes: int, box, cutneigh: float,
              threads: int = 1) -> dict:
    """The parts of a run's memory (bytes) on backend ``backend_name``: state, ghosts,
    cells, neighbours, types (per-type tables), and their total."""
    n = float(natoms)
    parts = {"state": n * (STATE_PER_ATOM + WRAP_PER_ATOM), "types": type_table_bytes(ntypes)}
    if backend_name == "reference":
        # no lists: per step a force array and per-atom temporaries of one row of pairs
        parts["state"] += n * 24 + n * 8 * 8
        parts["total"] = sum(parts.values())
        return parts
    ng = n * ghost_factor(box, cutneigh)
    single = precision == "single"
    per_all = CPU_PER_ALL + (12 * 1.25 if single else 0.0)
    parts["ghosts"] = ng * (per_all + GHOST_PER_GHOST)
    parts["cells"] = cell_count(box, cutneigh) * PER_CELL
    half = half_neighbors(natoms, box.volume, cutneigh)
    stride = min(1.5 * half, 1e6) + 16  # the backend's first row length (pair_kernels' guess)
    acc = 4 if single else 8
    parts["neighbors"] = n * (2 * 4 * stride * 1.25)
    parts["state"] += n * (per_all + CPU_PER_LOCAL + max(1, threads) * 3 * acc * 1.25)
    parts["total"] = sum(parts.values())
    return parts


def check_run(sim) -> dict:
    """At a run's set-up, before the backend allocates: LAMMPS's neighbour-bin bound, then
    the run's estimate against the limit. Returns the estimate's parts."""
    st, be = sim.state, sim.backend
    cut = float(sim.tables.cut_max) + float(sim.neighbor.skin)
    bins = lammps_bins(st.box, cut)
    if not bins <= MAX_BINS:
        raise MdgpuError(f"Too many neighbor bins: {bins:.3g} for the box "
                         f"({' x '.join(f'{v:.6g}' for v in st.box.lengths)}) and neighbour cutoff {cut:.6g} "
                         f"(LAMMPS's limit {MAX_BINS})")
    try:
        parts = run_bytes(be.name, be.precision, st.natoms, st.ntypes, st.box, cut, getattr(be, "nthreads", 1) or 1)
    except OverflowError:  # a cutoff so large that the estimate itself overflows
        raise MdgpuError(f"the neighbour cutoff {cut:.6g} is too large for the box "
                         f"({' x '.join(f'{v:.6g}' for v in st.box.lengths)}): its memory estimate overflows") from None
    check(f"the run ({st.natoms} atoms, {st.ntypes} atom types, {be.name} backend, {be.precision})",
          parts["total"], backend_limit(be))
    return parts


def array_bytes(*objs) -> int:
    """Bytes of the numpy-like arrays among the attributes of ``objs`` (what is held now)."""
    total = 0
    for obj in objs:
        for v in vars(obj).values():
            n = getattr(v, "nbytes", None)
            if isinstance(n, (int, np.integer)) and hasattr(v, "shape"):
                total += int(n)
    return total
