"""The cell grid of a changing box remade on the device at every list build (LAMMPS rebins at
every reneighbouring, Neighbor::setup_bins).

Why: a barostat (fix npt / nph, press/berendsen, box/relax) or fix deform changes the box on
the device, and the host sees the box only at its syncs (thermo / dump steps). Re-gridding
there alone would leave the builds in between with cells made for an older box: too narrow
once the box shrank (wrong lists without a wider stencil), too coarse once it grew (more
pairs tested). Here one thread recomputes, from the device box, what DeviceGrid (grid.py)
computes on the host: per periodic dimension nc = clamp(floor(extent / cut), 1, cap), the
cell size extent / nc and the stencil reach ceil(cut / size) (1 whenever the cells are at
least the cutoff), where cut is the list cutoff times grid.SAFETY and extent the box length
(orthogonal) or, for a triclinic box binned in lamda, extent 1 and cut the cutoff's lamda
reach cut |row d of h_inv| (Box.lamda_cutoff). A non-periodic dimension (orthogonal boxes
only) is re-gridded by the same rule over its current extent (shrink_wrap runs just before),
so that its cells stay at least the cutoff while a shrink-wrapped extent contracts; it has no
images, so its reach needs no image codes.

Layout: ctl (NCTL,) int32 control block; geom (NGEOM,) int64 geometry record (records.py:
NC*, R* written here; PX*, SMAX, CAP* read); lo, hi (3,) storage dtype (device frame); size
(3,) storage dtype, the orthogonal cell sizes wrap_and_index and box_new / box_assign keep;
old (9,) float64 box_change scratch whose slots 6..8 hold nc for box_new's size; hinv (6,)
storage dtype LAMMPS's h_inv. Arithmetic in float64 of the stored values.

Capacity: the cell arrays hold CAPX * CAPY * CAPZ cells (the flat index of a live grid stays
below it); a box that grew past it keeps nc = cap (bigger cells: still correct) and raises
ctl[CLAMPED], so that the host enlarges the arrays at its next sync. Image codes: the shift
table and the list entries' code bits are fixed between syncs (SMAX); a stencil that would
need a larger shift (a periodic length far below the cutoff) raises ctl[REGRID] (the run is
refused at the next sync) and is cut to what the codes hold.
"""
import math

from numba import cuda

from . import records as R
from .box_change import REGRID

from .control import CLAMPED, GRID_CHANGES  # noqa: E402  (their slots, listed with the others)


def regrid_cells(ctl, gate, geom, lo, hi, size, old, hinv, tri, cut):
    """One thread, at a build (gate ``gate``) of a changing box, before wrap_and_index."""
    if ctl[gate] == 0 or cuda.grid(1) != 0:
        return
    smax = geom[R.SMAX]
    changed = 0
    for d in range(3):
        periodic = geom[R.PX + d]
        if tri != 0:
            if d == 0:
                i0 = float(hinv[0])
                i5 = float(hinv[5])
                i4 = float(hinv[4])
                w = math.sqrt(i0 * i0 + i5 * i5 + i4 * i4)
            elif d == 1:
                i1 = float(hinv[1])
                i3 = float(hinv[3])
                w = math.sqrt(i1 * i1 + i3 * i3)
            else:
                w = abs(float(hinv[2]))
            c_d = cut * w
            extent = 1.0
        else:
            c_d = cut
            extent = float(hi[d]) - float(lo[d])
        cap = geom[R.CAPX + d]
        n = int(math.floor(extent / c_d))
        if n > cap:
            n = cap
            ctl[CLAMPED] = 1
        if n < 1:
            n = 1
        s = extent / n
        r = int(math.ceil(c_d / s))
        if r < 1:
            r = 1
        # the stencil's unwrapped u in [-r, n - 1 + r] has image shifts floor(u / n) within
        # [-ceil(r / n), (n - 1 + r) // n]: both within smax exactly when r <= smax n
        if periodic != 0 and r > smax * n:
            ctl[REGRID] = 1
            r = smax * n
        if n != geom[R.NCX + d]:
            changed = 1
        geom[R.NCX + d] = n
        geom[R.RX + d] = r
        if tri == 0:
            size[d] = s
            old[6 + d] = float(n)
    if changed != 0:
        ctl[GRID_CHANGES] += 1
