"""``compute ID GROUP chunk/atom bin/1d|bin/2d|bin/3d dim origin delta ... | type [keywords]``:
LAMMPS's per-atom chunk index (1..Nchunk, 0 = in no chunk) and the chunk count as its scalar.

Bins as LAMMPS's: per binned dimension the layers start at the bin boundary at or below the
box's lower bound (or ``bound`` value) counted from ``origin`` (lower|center|upper|value) in
steps of ``delta`` and end at the one at or above the upper bound; coordinates are the layer
centres; a periodic coordinate is remapped by one period first. ``discard mixed`` (the
binning default) puts atoms below the first layer into it when the lower bound is the box's
and drops the rest; ``no`` clamps; ``yes`` drops. ``compress yes`` renumbers the chunks that
hold atoms (chunk_id keeps the original ID). Defaults as LAMMPS: ``units lattice``, ``nchunk
once`` for bins in a box whose size does not change (else every), ``ids every``.

The assignment runs on the host copy of positions (storage order; the cuda backend copies
the state to the host on the steps a consumer asks for chunks). Consumers (fix ave/chunk,
com/chunk, temp/chunk) call :meth:`setup_chunks` then :meth:`compute_ichunk`, and may
:meth:`lock` the chunk count over an averaging window as LAMMPS's fixes do.
"""
from __future__ import annotations

import numpy as np

from ..errors import MdgpuError, NotSupportedError
from ..parse import integer, number
from ..styles import compute_style
from .base import Compute

LOWER, CENTER, UPPER, COORD = range(4)
ILLEGAL = "Illegal compute chunk/atom command"


@compute_style("chunk/atom")
class ComputeChunkAtom(Compute):
    peratom_flag = True
    scalar_flag = True

    def __init__(self, compute_id, group, bit):
        super().__init__(compute_id, group, bit)
        self.which = None            # "bin" | "type"
        self.dims, self.origin_flag, self.origin, self.delta = [], [], [], []
        self.nchunk_flag = None      # "once" | "every"; None: decided at init (bins)
        self.nchunk_set = False
        self.ids = "every"
        self.compress = False
        self.discard = None
        self.minflag = [LOWER] * 3
        self.maxflag = [UPPER] * 3
        self.minvalue = [0.0] * 3
        self.maxvalue = [0.0] * 3
        self.scale = "lattice"
        self.scaled = False
        self.limit = 0
        self.nchunk = 0
        self.coord = np.zeros((0, 0))
        self.chunk_id = None
        self.chunk_volume_scalar = 1.0
        self._setup_step = None
        self._ichunk_step = None
        self._ichunk = None
        self._stored = None          # (sorted ids, chunk) for ids once / nfreq
        self._lock = None            # (fix, start, stop)
        self.lockcount = 0

    @property
    def ncoord(self):
        return len(self.dims) if self.which == "bin" else 0

    @classmethod
    def from_args(cls, compute_id, group, bit, args, sim):
        self = cls(compute_id, group, bit)
        if not args:
            raise MdgpuError(f"{ILLEGAL}: missing argument(s)")
        style, k = args[0], 1
        ndim = {"bin/1d": 1, "bin/2d": 2, "bin/3d": 3}.get(style)
        if ndim:
            self.which = "bin"
            for _ in range(ndim):
                self._readdim(args, k, sim)
                k += 3
        elif style == "type":
            self.which = "type"
        elif style == "molecule":
            raise MdgpuError("Compute chunk/atom molecule for non-molecular system")
        elif style in ("bin/sphere", "bin/cylinder") or style[:2] in ("c_", "f_", "v_"):
            raise NotSupportedError(f"compute chunk/atom {style} is not supported by mdgpu")
        else:
            raise MdgpuError(f"{ILLEGAL}: unknown chunk style {style}")
        discard_set = False
        while k < len(args):
            key = args[k]
            need = {"bound": 4, "limit": 2}.get(key, 2)
            if key not in ("region", "nchunk", "limit", "ids", "compress", "discard", "bound",
                           "units", "pbc"):
                raise MdgpuError(f"Unknown compute chunk/atom keyword {key}")
            if k + need > len(args):
                raise MdgpuError(f"{ILLEGAL}: missing value for keyword {key}")
            val = args[k + 1]
            if key == "region":
                raise NotSupportedError("compute chunk/atom keyword region is not supported by mdgpu")
            if key == "nchunk":
                self.nchunk_flag = self._choice(key, val, ("once", "every"))
                self.nchunk_set = True
            elif key == "limit":
                self.limit = integer(val, "chunk/atom limit")
                if self.limit < 0:
                    raise MdgpuError(f"{ILLEGAL}: limit must not be negative")
                if self.limit:
                    raise NotSupportedError("compute chunk/atom limit is not supported by mdgpu")
            elif key == "ids":
                self.ids = self._choice(key, val, ("once", "nfreq", "every"))
            elif key == "compress":
                if val not in ("yes", "no", "on", "off", "true", "false", "1", "0"):
                    raise MdgpuError(f"Expected boolean parameter instead of '{val}' in input script or data file")
                self.compress = val in ("yes", "on", "true", "1")
            elif key == "discard":
                self.discard = self._choice(key, val, ("mixed", "no", "yes"))
                discard_set = True
            elif key == "bound":
                d = "xyz".find(val) if val in ("x", "y", "z") else -1
                if d < 0:
                    raise MdgpuError(f"{ILLEGAL}: bound dimension must be x, y or z, got {val}")
                lo, hi = args[k + 2], args[k + 3]
                self.minflag[d] = LOWER if lo == "lower" else COORD
                if lo != "lower":
                    self.minvalue[d] = number(lo, "chunk/atom bound")
                self.maxflag[d] = UPPER if hi == "upper" else COORD
                if hi != "upper":
                    self.maxvalue[d] = number(hi, "chunk/atom bound")
            elif key == "units":
                self.scale = self._choice(key, val, ("box", "lattice", "reduced"))
            elif key == "pbc":
                self._choice(key, val, ("no", "yes"))  # only bin/sphere and bin/cylinder use it
            k += need
        if not self.nchunk_set:
            if self.which == "bin" and self.scale == "reduced":
                self.nchunk_flag = "once"
            if self.which == "type":
                self.nchunk_flag = "once"
            if self.compress:
                self.nchunk_flag = "every"
        if not discard_set:
            self.discard = "mixed" if self.which == "bin" else "yes"
        if self.which != "bin" and self.discard == "mixed":
            raise MdgpuError("Compute chunk/atom without bins cannot use discard mixed")
        if self.which == "bin":
            # a delta <= 0 or a dimension binned twice
            if any(d <= 0.0 for d in self.delta) or len(set(self.dims)) != len(self.dims):
                raise MdgpuError(f"Illegal compute chunk/atom {style} command")
        if self.which == "bin" and sim.state.box.triclinic and self.scale != "reduced":
            raise MdgpuError("Compute chunk/atom for triclinic boxes requires units reduced")
        if self.scale != "lattice":
            self.scaled = True
        return self

    @staticmethod
    def _choice(key, val, allowed):
        if val not in allowed:
            raise MdgpuError(f"{ILLEGAL}: {key} must be {' or '.join(allowed)}, got {val}")
        return val

    def _readdim(self, args, k, sim):
        if len(args) < k + 3:
            raise MdgpuError(f"{ILLEGAL}: missing argument(s)")
        dim = "xyz".find(args[k]) if args[k] in ("x", "y", "z") else -1
        if dim < 0:
            raise MdgpuError(f"Illegal compute chunk/atom dimension {args[k]}")
        if dim == 2 and sim.state.box.dimension == 2:
            raise MdgpuError("Cannot use compute chunk/atom bin z for 2d model")
        flag = {"lower": LOWER, "center": CENTER, "upper": UPPER}.get(args[k + 1], COORD)
        self.dims.append(dim)
        self.origin_flag.append(flag)
        self.origin.append(number(args[k + 1], "bin origin") if flag == COORD else 0.0)
        self.delta.append(number(args[k + 2], "bin delta"))

    def at_definition(self, sim, spacing):
        """Scale lengths by the lattice spacings (``units lattice``) when the compute is defined."""
        if self.scaled:
            return
        for m, d in enumerate(self.dims):
            s = float(spacing[d])
            self.delta[m] *= s
            if self.origin_flag[m] == COORD:
                self.origin[m] *= s
            # LAMMPS scales the bound of dimension m (the m-th binned one's index into x y z),
            # not of the binned dimension: kept, so bounds mean what they mean in LAMMPS
            if self.minflag[m] == COORD:
                self.minvalue[m] *= s
            if self.maxflag[m] == COORD:
                self.maxvalue[m] *= s
        self.scaled = True

    def init(self, sim):
        if self.which == "bin" and sim.state.box.triclinic and self.scale != "reduced":
            # the box turned triclinic after the definition (LAMMPS checks only there)
            raise NotSupportedError("compute chunk/atom bins in box or lattice units of a triclinic "
                                    "box are not supported by mdgpu")
        if not self.scaled:
            raise MdgpuError(f"compute chunk/atom {self.id}: units lattice needs the lattice "
                             "spacings (at_definition was not called)")
        if self.which == "bin" and not self.nchunk_set and not self.compress and self.scale != "reduced":
            changes = sim.state.box.shrink_wrapped or any(getattr(f, "box_change", False) for f in sim.fixes)
            if not changes and self.nchunk_flag == "every" and self._setup_step is not None:
                self._setup_step = None
            self.nchunk_flag = "every" if changes else "once"
        if self.ids == "once" and self.nchunk_flag != "once":
            raise MdgpuError("Compute chunk/atom ids once but nchunk is not once")

    # --- locks (fix ave/chunk over an Nfreq window, or forever for running averages) -----
    def lock(self, fix, start, stop):
        if self._lock is None:
            self._lock = (fix, start, stop)
            return
        if (start, stop) != self._lock[1:]:
            raise MdgpuError("Two fix commands using same compute chunk/atom command in incompatible ways")
        self._lock = (fix, start, stop)

    def unlock(self, fix):
        if self._lock is not None and self._lock[0] is fix:
            self._lock = None

    # --- chunks -------------------------------------------------------------------------
    def _bounds(self, st):
        """(binlo, binhi, x) in the coordinates bins are made in (box or reduced)."""
        box = st.box
        lo = np.asarray(box.lo, dtype=np.float64)
        hi = np.asarray(box.hi, dtype=np.float64)
        x = st.x
        if self.scale == "reduced":
            # triclinic: LAMMPS's x2lamda (bins are planes of the tilted cell); orthogonal:
            # the same map written as a division, as before
            x = box.x2lamda(x) if box.triclinic else (x - lo) / (hi - lo)
            lo, hi = np.zeros(3), np.ones(3)
        binlo, binhi = lo.copy(), hi.copy()
        for d in range(3):
            if self.minflag[d] == COORD:
                binlo[d] = self.minvalue[d]
            if self.maxflag[d] == COORD:
                binhi[d] = self.maxvalue[d]
        return lo, hi, binlo, binhi, x

    def setup_chunks(self, sim) -> int:
        """The number of chunks now (LAMMPS's setup_chunks): once per step, not while locked,
        only the first time for ``nchunk once``."""
        if self._setup_step == sim.step:
            return self.nchunk
        if self._lock is not None or (self.nchunk_flag == "once" and self._setup_step is not None):
            return self.nchunk
        self._setup_step = sim.step
        st = sim.state
        sim.backend.sync_to_host(st)
        box = st.box
        if self.which == "bin":
            self.nchunk = self._setup_bins(st)
            vol = box.volume
            L = box.lengths
            for m, d in enumerate(self.dims):
                vol *= self.delta[m] / (1.0 if self.scale == "reduced" else L[d])
            self.chunk_volume_scalar = vol
        else:
            self.chunk_volume_scalar = box.volume
        raw, excl = self._assign(st)
        if self.which == "type":
            self.nchunk = st.ntypes
        if self.compress:
            present = np.unique(raw[~excl])
            self.chunk_id = present.astype(np.int64)
            self.nchunk = len(present)
        self._ichunk_step = None
        return self.nchunk

    def _setup_bins(self, st):
        _, _, binlo, binhi, _ = self._bounds(st)
        self._offset, self._nlayers = [], []
        for m, d in enumerate(self.dims):
            delta, inv = self.delta[m], 1.0 / self.delta[m]
            flag = self.origin_flag[m]
            origin = {LOWER: binlo[d], UPPER: binhi[d], CENTER: 0.5 * (binlo[d] + binhi[d])}.get(flag, self.origin[m])
            if origin < binlo[d]:
                n = int((binlo[d] - origin) * inv)
                lo = origin + n * delta
            else:
                n = int((origin - binlo[d]) * inv)
                lo = origin - n * delta
                if lo > binlo[d]:
                    lo -= delta
            if origin < binhi[d]:
                n = int((binhi[d] - origin) * inv)
                hi = origin + n * delta
                if hi < binhi[d]:
                    hi += delta
            else:
                n = int((origin - binhi[d]) * inv)
                hi = origin - n * delta
            if lo > hi:
                raise MdgpuError("Invalid bin bounds in compute chunk/atom")
            self._offset.append(lo)
            self._nlayers.append(int((hi - lo) * inv + 0.5))
        centres = [self._offset[m] + (np.arange(n) + 0.5) * self.delta[m] for m, n in enumerate(self._nlayers)]
        grids = np.meshgrid(*centres, indexing="ij")
        self.coord = np.stack([g.ravel() for g in grids], axis=1)
        return int(np.prod(self._nlayers))

    def _assign(self, st):
        """(raw chunk IDs before compression and the discard rule of non-bin styles, excluded)."""
        excl = ~st.in_group(self.bit)
        if self.which == "type":
            return st.types.astype(np.int64), excl
        lo, hi, _, _, x = self._bounds(st)
        excl = excl.copy()
        ibin = np.zeros(st.natoms, dtype=np.int64)
        for m, d in enumerate(self.dims):
            xr = x[:, d].copy()
            if st.box.periodic[d]:
                prd = hi[d] - lo[d]
                xr = np.where(xr < lo[d], xr + prd, xr)
                xr = np.where(xr >= hi[d], xr - prd, xr)
            off, inv, top = self._offset[m], 1.0 / self.delta[m], self._nlayers[m] - 1
            b = np.trunc((xr - off) * inv).astype(np.int64)
            b = np.where(xr < off, b - 1, b)
            if self.discard == "mixed":
                # clamped into the end layers where the bound is the box face, else dropped
                if self.minflag[d] == LOWER:
                    b = np.maximum(b, 0)
                else:
                    excl |= b < 0
                if self.maxflag[d] == UPPER:
                    b = np.minimum(b, top)
                else:
                    excl |= b > top
            elif self.discard == "no":
                b = np.clip(b, 0, top)
            else:
                excl |= (b < 0) | (b > top)
            ibin = ibin * self._nlayers[m] + np.clip(b, 0, top)
        return ibin + 1, excl

    def compute_ichunk(self, sim) -> np.ndarray:
        """Chunk index per atom (int64, storage order; 0 = excluded), once per step."""
        st = sim.state
        if self._ichunk_step == sim.step and self._ichunk is not None and len(self._ichunk) == st.natoms:
            return self._ichunk
        if self._setup_step is None:
            self.setup_chunks(sim)
        sim.backend.sync_to_host(st)
        restore = (self.ids == "once" and self._stored is not None) or (
            self.ids == "nfreq" and self._lock is not None and sim.step > self._lock[1] and self._stored is not None)
        if restore:
            sid, sch = self._stored
            pos = np.clip(np.searchsorted(sid, st.ids), 0, max(len(sid) - 1, 0))
            ichunk = np.where((len(sid) > 0) & (sid[pos] == st.ids), sch[pos], 0) if len(sid) else np.zeros(st.natoms, np.int64)
        else:
            raw, excl = self._assign(st)
            ichunk = raw.copy()
            if self.compress:
                ids = self.chunk_id if self.chunk_id is not None else np.zeros(0, np.int64)
                pos = np.clip(np.searchsorted(ids, raw), 0, max(len(ids) - 1, 0))
                found = (len(ids) > 0) & (ids[pos] == raw) if len(ids) else np.zeros(len(raw), bool)
                if self.which == "bin" or self.discard != "no":
                    excl = excl | ~found
                    ichunk = pos + 1
                else:
                    ichunk = np.where(found, pos + 1, self.nchunk)
            elif self.discard == "no":
                if self.which != "bin":
                    ichunk = np.where((ichunk < 1) | (ichunk > self.nchunk), self.nchunk, ichunk)
            else:
                excl = excl | (ichunk < 1) | (ichunk > self.nchunk)
            ichunk = np.where(excl, 0, ichunk).astype(np.int64)
            if self.ids == "once" or (self.ids == "nfreq" and self._lock is not None):
                order = np.argsort(st.ids)
                self._stored = (st.ids[order].copy(), ichunk[order].copy())
        self._ichunk = ichunk
        self._ichunk_step = sim.step
        return ichunk

    def compute_peratom(self, sim):
        self.setup_chunks(sim)
        return self.compute_ichunk(sim).astype(np.float64)

    def compute_scalar(self, sim):
        self.peratom(sim)
        return float(self.nchunk)

    def clear(self):
        super().clear()
        self._ichunk_step = None


def find_chunk(sim, chunk_id, what):
    """The chunk/atom compute ``chunk_id`` for a consumer, or LAMMPS's refusals."""
    comp = getattr(sim, "computes", {}).get(chunk_id)
    if comp is None or comp.style != "chunk/atom":
        raise MdgpuError(f"Chunk/atom compute {chunk_id} does not exist or is incorrect style for {what}")
    return comp
