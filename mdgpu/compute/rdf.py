"""``compute ID GROUP rdf Nbin [itype jtype ...] [cutoff Rc]``: LAMMPS's radial distribution
function as a global array of Nbin rows, columns r, then g(r) and coord(r) per type pair.

Normalisation as LAMMPS's compute rdf: bin m spans [m dr, (m+1) dr), dr = Rc / Nbin with Rc the
largest pair cutoff (or the ``cutoff`` keyword); the shell's share of the box is
vfrac = 4 pi (r_hi^3 - r_lo^3) / (3 V) (pi (r_hi^2 - r_lo^2) / A in 2-D); for a pair (I, J)
of type ranges, icount / jcount are the group atoms of the I / J types and duplicates the
atoms in both, normfac = jcount - duplicates / icount, g = hist / (vfrac normfac icount) and
coord is the running sum of g vfrac normfac. Ordered pairs (i, j) with i of I and j of J
types are counted, every periodic image within Rc included (a box smaller than 2 Rc counts
an atom's own images, as LAMMPS's ghost atoms do).

The pair search is an njit cell search over the HOST copy of the positions (float64, N x 3,
storage order); on the cuda backend the state is copied to the host at the steps the compute
is invoked (output steps only), and the histogram is made there.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..errors import MdgpuError, NotSupportedError
from ..parse import integer, number, type_bounds
from ..styles import compute_style
from .base import Compute


@njit(cache=True)
def _histogram(x, types, lo, L, imaged, rc, delrinv, nbin, pair_hist, npair_hist, nhist):
    """Counts of ordered pairs (i, j, image) with r < Rc per histogram and bin.

    x: (n, 3) float64 group positions; types int32 (n); lo, L: box lower corner and lengths;
    imaged: (3,) int64, 1 where the dimension has periodic images; pair_hist (nt+1, nt+1, k):
    histograms the ordered type pair feeds, npair_hist how many of them. Returns
    (nhist, nbin) float64."""
    n = x.shape[0]
    hist = np.zeros((nhist, nbin))
    ncell = np.ones(3, dtype=np.int64)
    reach = np.zeros(3, dtype=np.int64)
    cs = np.empty(3)
    for d in range(3):
        if imaged[d] == 1:
            ncell[d] = max(1, int(L[d] / rc))
            cs[d] = L[d] / ncell[d]
            reach[d] = int(math.ceil(rc / cs[d]))
        else:
            # no images: one slab of cells over the atoms' extent (they may sit outside lo/hi)
            lo_d = 1e300
            hi_d = -1e300
            for i in range(n):
                lo_d = min(lo_d, x[i, d])
                hi_d = max(hi_d, x[i, d])
            ext = max(hi_d - lo_d, 0.0)
            ncell[d] = max(1, min(int(ext / rc), 1000))
            cs[d] = max(ext / ncell[d], 1e-300)
            reach[d] = int(math.ceil(rc / cs[d])) if ext > 0.0 else 0
    base = np.empty(3)
    xw = np.empty((n, 3))
    cell = np.empty(n, dtype=np.int64)
    for d in range(3):
        if imaged[d] == 1:
            base[d] = lo[d]
        else:
            b = 1e300
            for i in range(n):
                b = min(b, x[i, d])
            base[d] = b if n > 0 else 0.0
    for i in range(n):
        c = 0
        for d in range(3):
            v = x[i, d]
            if imaged[d] == 1:
                v -= math.floor((v - lo[d]) / L[d]) * L[d]
            xw[i, d] = v
            k = int((v - base[d]) / cs[d])
            k = min(max(k, 0), ncell[d] - 1)
            c = c * ncell[d] + k
        cell[i] = c
    total = ncell[0] * ncell[1] * ncell[2]
    start = np.zeros(total + 1, dtype=np.int64)
    for i in range(n):
        start[cell[i] + 1] += 1
    for c in range(total):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    for i in range(n):
        order[fill[cell[i]]] = i
        fill[cell[i]] += 1
    rcsq = rc * rc
    for i in range(n):
        ti = types[i]
        c = cell[i]
        k2 = c % ncell[2]
        k1 = (c // ncell[2]) % ncell[1]
        k0 = c // (ncell[2] * ncell[1])
        for a in range(k0 - reach[0], k0 + reach[0] + 1):
            if imaged[0] == 0 and (a < 0 or a >= ncell[0]):
                continue
            ia = a // ncell[0]
            ca = a - ia * ncell[0]
            for b in range(k1 - reach[1], k1 + reach[1] + 1):
                if imaged[1] == 0 and (b < 0 or b >= ncell[1]):
                    continue
                ib = b // ncell[1]
                cb = b - ib * ncell[1]
                for e in range(k2 - reach[2], k2 + reach[2] + 1):
                    if imaged[2] == 0 and (e < 0 or e >= ncell[2]):
                        continue
                    ie = e // ncell[2]
                    ce = e - ie * ncell[2]
                    cc = (ca * ncell[1] + cb) * ncell[2] + ce
                    for q in range(start[cc], start[cc + 1]):
                        j = order[q]
                        if j == i and ia == 0 and ib == 0 and ie == 0:
                            continue
                        tj = types[j]
                        nh = npair_hist[ti, tj]
                        if nh == 0:
                            continue
                        # the image's position first, as a ghost atom's coordinate
                        dx = xw[i, 0] - (xw[j, 0] + ia * L[0])
                        dy = xw[i, 1] - (xw[j, 1] + ib * L[1])
                        dz = xw[i, 2] - (xw[j, 2] + ie * L[2])
                        rsq = dx * dx + dy * dy + dz * dz
                        if rsq > 4.0 * rcsq:
                            continue
                        m = int(math.sqrt(rsq) * delrinv)
                        if m >= nbin:
                            continue
                        for h in range(nh):
                            hist[pair_hist[ti, tj, h], m] += 1.0
    return hist


@compute_style("rdf")
class ComputeRDF(Compute):
    """g(r) and coordination numbers per type pair (a global array, intensive)."""

    array_flag = True

    def __init__(self, compute_id, group, bit, nbin, pairs, cutoff, ntypes):
        super().__init__(compute_id, group, bit)
        self.nbin = nbin
        self.pairs = pairs            # [(ilo, ihi, jlo, jhi)]
        self.cutoff = cutoff          # None: the pair style's largest cutoff
        self.ntypes = ntypes
        self.size_array_rows = nbin
        self.size_array_cols = 1 + 2 * len(pairs)
        # which histograms an ordered type pair (i, j) feeds (a pair may be in several)
        n = ntypes + 1
        self._npair = np.zeros((n, n), dtype=np.int64)
        feeds = [[[] for _ in range(n)] for _ in range(n)]
        for m, (ilo, ihi, jlo, jhi) in enumerate(pairs):
            for i in range(ilo, ihi + 1):
                for j in range(jlo, jhi + 1):
                    feeds[i][j].append(m)
        k = max(1, max(len(feeds[i][j]) for i in range(n) for j in range(n)))
        self._pair_hist = np.zeros((n, n, k), dtype=np.int64)
        for i in range(n):
            for j in range(n):
                self._npair[i, j] = len(feeds[i][j])
                self._pair_hist[i, j, :len(feeds[i][j])] = feeds[i][j]
        self.delr = None

    @classmethod
    def from_args(cls, compute_id, group, bit, args, sim):
        usage = "compute ID group rdf Nbin [itype jtype ...] [cutoff Rc]"
        if not args:
            raise MdgpuError(f"Illegal compute rdf command: missing Nbin (usage: {usage})")
        nbin = integer(args[0], "Nbin")
        if nbin < 1:
            raise MdgpuError(f"Illegal compute rdf command: Nbin must be at least 1, got {args[0]}")
        rest = list(args[1:])
        npair_words = rest.index("cutoff") if "cutoff" in rest else len(rest)
        cutoff = None
        k = npair_words
        while k < len(rest):
            if rest[k] != "cutoff":
                raise MdgpuError(f"Illegal compute rdf command: unknown keyword {rest[k]}")
            if k + 2 > len(rest):
                raise MdgpuError("Illegal compute rdf command: missing value for keyword cutoff")
            rc = number(rest[k + 1], "rdf cutoff")
            cutoff = rc if rc > 0.0 else None  # LAMMPS: a cutoff <= 0 means the pair cutoff
            k += 2
        words = rest[:npair_words]
        ntypes = sim.state.ntypes
        if not words:
            pairs = [(1, ntypes, 1, ntypes)]
        else:
            if len(words) % 2:
                raise MdgpuError("Illegal compute rdf command: type arguments come in pairs (itype jtype)")
            pairs = [type_bounds(words[k], ntypes) + type_bounds(words[k + 1], ntypes)
                     for k in range(0, len(words), 2)]
        return cls(compute_id, group, bit, nbin, pairs, cutoff, ntypes)

    def init(self, sim):
        if sim.neighbor.exclude:  # LAMMPS's rdf counts through a list that leaves them out
            raise NotSupportedError("compute rdf with neigh_modify exclude is not supported by mdgpu")
        if sim.state.box.triclinic:
            raise NotSupportedError("compute rdf in a triclinic box is not supported by mdgpu")
        tables = getattr(sim, "tables", None)
        cutforce = tables.cut_max if tables is not None and sim.pair is not None else None
        if cutforce is None and self.cutoff is None:
            raise MdgpuError("Compute rdf requires a pair style be defined or cutoff specified")
        if self.cutoff is not None:
            skin = sim.neighbor.skin
            mycutneigh = self.cutoff + skin
            # mdgpu has no comm_modify cutoff: the ghost range is the force cutoff + skin
            cutghost = cutforce + skin if cutforce is not None else 0.0
            if mycutneigh > cutghost:
                raise MdgpuError(f"Compute rdf cutoff plus skin {mycutneigh!r} exceeds ghost atom range "
                                 f"{cutghost!r} - use comm_modify cutoff command to increase it")
            if cutforce is not None and mycutneigh < cutforce + skin:
                sim.reporter.warning(sim, "Compute rdf cutoff less than neighbor cutoff - "
                                          "forcing a needless neighbor list build")
            self.delr = self.cutoff / self.nbin
        else:
            self.delr = cutforce / self.nbin

    def _norm(self, st):
        """(icount, jcount, duplicates) per histogram from the group's type counts."""
        counts = np.bincount(st.types[st.in_group(self.bit)], minlength=self.ntypes + 1)
        out = []
        for ilo, ihi, jlo, jhi in self.pairs:
            ic = int(counts[ilo:ihi + 1].sum())
            jc = int(counts[jlo:jhi + 1].sum())
            dup = int(sum(counts[t] for t in range(max(ilo, jlo), min(ihi, jhi) + 1)))
            out.append((ic, jc, dup))
        return out

    def array(self, sim):
        """The Nbin x (1 + 2 npairs) array (LAMMPS's compute_array), once per step."""
        return self._cached("array", sim, self.compute_array)

    def compute_array(self, sim):
        if self.delr is None:
            self.init(sim)
        st = sim.state
        sim.backend.sync_to_host(st)
        nbin, delr = self.nbin, self.delr
        sel = st.in_group(self.bit)
        box = st.box
        imaged = np.array([1 if p else 0 for p in box.image_periodic], dtype=np.int64)
        lo = np.asarray(box.lo, dtype=np.float64)
        L = np.asarray(box.lengths, dtype=np.float64)
        hist = _histogram(np.ascontiguousarray(st.x[sel], dtype=np.float64),
                          np.ascontiguousarray(st.types[sel], dtype=np.int64), lo, L, imaged,
                          nbin * delr, 1.0 / delr, nbin, self._pair_hist, self._npair, len(self.pairs))
        out = np.zeros((nbin, self.size_array_cols))
        out[:, 0] = (np.arange(nbin) + 0.5) * delr
        if box.dimension == 3:
            constant = 4.0 * math.pi / (3.0 * L[0] * L[1] * L[2])
            shell = lambda r: r * r * r  # noqa: E731
        else:
            constant = math.pi / (L[0] * L[1])
            shell = lambda r: r * r  # noqa: E731
        for m, (ic, jc, dup) in enumerate(self._norm(st)):
            normfac = float(jc) - float(dup) / ic if ic > 0 else 0.0
            ncoord = 0.0
            for b in range(nbin):
                rlower, rupper = b * delr, (b + 1) * delr
                vfrac = constant * (shell(rupper) - shell(rlower))
                gr = hist[m, b] / (vfrac * normfac * ic) if vfrac * normfac != 0.0 else 0.0
                if ic != 0:
                    ncoord += gr * vfrac * normfac
                out[b, 1 + 2 * m] = gr
                out[b, 2 + 2 * m] = ncoord
        return out
