"""The per-atom force of fix wall/region (LAMMPS's FixWallRegion::post_force with its Region's
match and surface_interior/surface_exterior): one plain scalar function used jitted on the host
and inlined on the device. Regions: block, sphere, cylinder, prism, plane and cone, each side in or out
(side out: the atoms live outside the region and its outer surface is the wall); interaction
styles: mdgpu.wallmath's (lj93 lj126 lj1043 harmonic) with its coefficients, and morse.

Parameters are one float64 array ``q`` (layout below, built by ``region_parameters``);
everything is float64. Units: distance, force, energy of the run's unit style.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit
from numba.extending import register_jitable

from .wallmath import NCOEFF, wall_terms

BLOCK, SPHERE, CYLINDER, PRISM, PLANE = 0, 1, 2, 3, 4
CONE = 5
MORSE = 16  # beside wallmath's styles; coefficients: 2 eps alpha, alpha, sigma, eps, ..., offset
SHAPE, INTERIOR, LO, HI, CTR, RADIUS, STYLE, CUTOFF, COEFF = 0, 1, 2, 5, 8, 11, 12, 13, 14
AXIS = COEFF + NCOEFF  # cylinder: axis; its centre (c1, c2) in CTR, its lo/hi in LO, HI
CORNERS = AXIS + 1     # prism: 8 corners (x fastest, then y, then z), 3 each
FACES = CORNERS + 24   # prism: 6 inward unit normals (xy, xz, yz planes; lo face first); plane: its
                       # unit normal (its point in CTR)
TRI = FACES + 18       # prism: 12 triangles (2 a face), 3 corner indices each
HINV = TRI + 36        # prism: h^-1 (upper triangular: 00 01 02 11 12 22), box to fractional
NPARAM = HINV + 6
RADHI, MAXRAD = HI + 1, HI + 2  # cone: axis, centre, lo/hi as a cylinder's, radlo in RADIUS, radhi, max radius
BIG = 1.0e20  # LAMMPS's initial nearest distance squared, and "no contact" here

# LAMMPS's RegPrism triangle table: right-hand order gives the inward normal
_PRISM_TRI = ((0, 1, 3), (0, 3, 2), (4, 7, 5), (4, 6, 7), (0, 4, 5), (0, 5, 1),
              (2, 7, 6), (2, 3, 7), (2, 6, 4), (2, 4, 0), (1, 5, 7), (1, 7, 3))


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def prism_geometry(lo, hi, xy, xz, yz):
    """(corners 8 x 3, inward unit face normals 6 x 3) of a prism, formed in LAMMPS's
    operation order (RegPrism's constructor), so contacts agree to the last bit."""
    xlo, ylo, zlo = (float(v) for v in lo)
    a = [float(hi[0]) - xlo, 0.0, 0.0]
    b = [float(xy), float(hi[1]) - ylo, 0.0]
    c = [float(xz), float(yz), float(hi[2]) - zlo]
    o = [xlo, ylo, zlo]
    corners = [o,
               [o[d] + a[d] for d in range(3)],
               [o[d] + b[d] for d in range(3)],
               [o[d] + a[d] + b[d] for d in range(3)],
               [o[d] + c[d] for d in range(3)],
               [o[d] + a[d] + c[d] for d in range(3)],
               [o[d] + b[d] + c[d] for d in range(3)],
               [o[d] + a[d] + b[d] + c[d] for d in range(3)]]
    faces = [_cross(a, b), _cross(b, a), _cross(c, a), _cross(a, c), _cross(b, c), _cross(c, b)]
    for f in faces:
        scale = 1.0 / math.sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2])
        f[0] *= scale
        f[1] *= scale
        f[2] *= scale
    return np.array(corners), np.array(faces)


def morse_coefficients(epsilon, alpha, sigma, cutoff):
    """The NCOEFF coefficients of a morse wall (FixWallRegion::init's coeff1 and offset)."""
    c = np.zeros(NCOEFF)
    c[0] = 2 * epsilon * alpha
    c[1], c[2], c[3] = alpha, sigma, epsilon
    alpha_dr = -alpha * (cutoff - sigma)
    c[NCOEFF - 1] = epsilon * (math.exp(2.0 * alpha_dr) - 2.0 * math.exp(alpha_dr))
    return c


def _terms(q, r):
    """(force magnitude away from the surface, energy) at distance r from the wall."""
    c = q[COEFF:COEFF + NCOEFF]
    if int(q[STYLE]) == MORSE:
        dexp = math.exp(-c[1] * (r - c[2]))
        return c[0] * (dexp * dexp - dexp), c[3] * (dexp * dexp - 2.0 * dexp) - c[NCOEFF - 1]
    return wall_terms(int(q[STYLE]), r, c)


register_jitable(_terms)


def _contact(q, r, dx, dy, dz):
    """(fx, fy, fz, energy) of one contact at distance r along (dx, dy, dz) from the surface."""
    fwall, eng = _terms(q, r)
    rinv = 1.0 / r
    return fwall * dx * rinv, fwall * dy * rinv, fwall * dz * rinv, eng


register_jitable(_contact)


def _face_dot(q, i, x0, x1, x2):
    """Signed distance of the atom from prism face i along its inward normal."""
    k = CORNERS + (21 if i % 2 == 1 else 0)  # even faces pass through the lo corner, odd the hi
    f = FACES + 3 * i
    return (x0 - q[k]) * q[f] + (x1 - q[k + 1]) * q[f + 1] + (x2 - q[k + 2]) * q[f + 2]


register_jitable(_face_dot)


def _cylinder_frame(q, x0, x1, x2):
    """(axis, coordinate along it, the other two coordinates, their offsets from the axis, the
    distance from the axis) of a cylinder."""
    axis = int(q[AXIS])
    along = x0 if axis == 0 else (x1 if axis == 1 else x2)
    p1 = x1 if axis == 0 else x0
    p2 = x1 if axis == 2 else x2
    del1 = p1 - q[CTR]
    del2 = p2 - q[CTR + 1]
    return axis, along, p1, p2, del1, del2, math.sqrt(del1 * del1 + del2 * del2)


register_jitable(_cylinder_frame)


def _segment(q, ia, ib, c0, c1, c2):
    """Region::point_on_line_segment: the point of corner segment ia-ib nearest (c0, c1, c2)."""
    a = CORNERS + 3 * ia
    b = CORNERS + 3 * ib
    ba0 = q[b] - q[a]
    ba1 = q[b + 1] - q[a + 1]
    ba2 = q[b + 2] - q[a + 2]
    t = ((c0 - q[a]) * ba0 + (c1 - q[a + 1]) * ba1 + (c2 - q[a + 2]) * ba2) / (ba0 * ba0 + ba1 * ba1 + ba2 * ba2)
    if t <= 0.0:
        return q[a], q[a + 1], q[a + 2]
    if t >= 1.0:
        return q[b], q[b + 1], q[b + 2]
    return q[a] + t * ba0, q[a + 1] + t * ba1, q[a + 2] + t * ba2


register_jitable(_segment)


def _separation(x0, x1, x2, n0, n1, n2):
    """Region::add_contact: (r, dx, dy, dz), the atom minus its nearest surface point."""
    dx = x0 - n0
    dy = x1 - n1
    dz = x2 - n2
    return math.sqrt(dx * dx + dy * dy + dz * dz), dx, dy, dz


register_jitable(_separation)


# --- per shape: match (0: the atom is on the wrong side of the surface, Region::match fails,
# LAMMPS's error; 1: it may touch the surface; 2: it cannot, surface_interior/exterior's early
# returns), face m (the contacts of an atom inside a block, prism or cylinder: (r, dx, dy, dz),
# its distance from the face and the vector from the face to it, r = BIG for none) and nearest
# (the one contact of a sphere or of an atom outside a block, cylinder or prism) ------------------

def _match_block(q, x0, x1, x2):
    inside = (q[LO] <= x0 <= q[HI] and q[LO + 1] <= x1 <= q[HI + 1] and q[LO + 2] <= x2 <= q[HI + 2])
    interior = q[INTERIOR] > 0.5
    if inside != interior:
        return 0
    if interior:
        return 1
    cut = q[CUTOFF]
    if (x0 <= q[LO] - cut or x0 >= q[HI] + cut or x1 <= q[LO + 1] - cut or x1 >= q[HI + 1] + cut
            or x2 <= q[LO + 2] - cut or x2 >= q[HI + 2] + cut):
        return 2
    if q[LO] < x0 < q[HI] and q[LO + 1] < x1 < q[HI + 1] and q[LO + 2] < x2 < q[HI + 2]:
        return 2
    return 1


def _face_block(q, m, x0, x1, x2):
    d = m // 2  # faces x lo, x hi, y lo, ...
    xd = x0 if d == 0 else (x1 if d == 1 else x2)
    delta = q[HI + d] - xd if m % 2 == 1 else xd - q[LO + d]
    sign = -delta if m % 2 == 1 else delta
    return delta, sign if d == 0 else 0.0, sign if d == 1 else 0.0, sign if d == 2 else 0.0


def _nearest_block(q, x0, x1, x2):
    return _separation(x0, x1, x2, min(max(x0, q[LO]), q[HI]), min(max(x1, q[LO + 1]), q[HI + 1]),
                       min(max(x2, q[LO + 2]), q[HI + 2]))


def _match_sphere(q, x0, x1, x2):
    dx = x0 - q[CTR]
    dy = x1 - q[CTR + 1]
    dz = x2 - q[CTR + 2]
    inside = dx * dx + dy * dy + dz * dz <= q[RADIUS] * q[RADIUS]
    if inside != (q[INTERIOR] > 0.5):
        return 0
    if inside and math.sqrt(dx * dx + dy * dy + dz * dz) == 0.0:  # no contact at the centre
        return 2
    return 1


def _face_none(q, m, x0, x1, x2):
    return BIG, 0.0, 0.0, 0.0


def _nearest_sphere(q, x0, x1, x2):
    dx = x0 - q[CTR]
    dy = x1 - q[CTR + 1]
    dz = x2 - q[CTR + 2]
    radius = q[RADIUS]
    r = math.sqrt(dx * dx + dy * dy + dz * dz)
    s = 1.0 - radius / r
    return (radius - r) if q[INTERIOR] > 0.5 else (r - radius), dx * s, dy * s, dz * s


def _match_cylinder(q, x0, x1, x2):
    axis, along, p1, p2, del1, del2, r = _cylinder_frame(q, x0, x1, x2)
    radius = q[RADIUS]
    interior = q[INTERIOR] > 0.5
    inside = r <= radius and along >= q[LO] and along <= q[HI]
    if inside != interior:
        return 0
    if interior:
        return 1
    cut = q[CUTOFF]
    if r >= radius + cut or along <= q[LO] - cut or along >= q[HI] + cut:
        return 2
    if r < radius and along > q[LO] and along < q[HI]:
        return 2
    return 1


def _face_cylinder(q, m, x0, x1, x2):
    axis, along, p1, p2, del1, del2, r = _cylinder_frame(q, x0, x1, x2)
    radius = q[RADIUS]
    if m == 0:  # the curved side (none on the axis)
        if r <= 0.0:
            return BIG, 0.0, 0.0, 0.0
        a = del1 * (1.0 - radius / r)
        b = del2 * (1.0 - radius / r)
        if axis == 0:
            return radius - r, 0.0, a, b
        if axis == 1:
            return radius - r, a, 0.0, b
        return radius - r, a, b, 0.0
    delta = along - q[LO] if m == 1 else q[HI] - along  # the lo end, then the hi end
    sign = delta if m == 1 else -delta
    return delta, sign if axis == 0 else 0.0, sign if axis == 1 else 0.0, sign if axis == 2 else 0.0


def _nearest_cylinder(q, x0, x1, x2):
    axis, along, p1, p2, del1, del2, r = _cylinder_frame(q, x0, x1, x2)
    radius = q[RADIUS]
    if r > radius:
        s1 = q[CTR] + del1 * radius / r
        s2 = q[CTR + 1] + del2 * radius / r
    else:
        s1 = p1
        s2 = p2
    sa = min(max(along, q[LO]), q[HI])
    if axis == 0:
        return _separation(x0, x1, x2, sa, s1, s2)
    if axis == 1:
        return _separation(x0, x1, x2, s1, sa, s2)
    return _separation(x0, x1, x2, s1, s2, sa)


def _match_prism(q, x0, x1, x2):
    d0 = x0 - q[LO]
    d1 = x1 - q[LO + 1]
    d2 = x2 - q[LO + 2]
    la = q[HINV] * d0 + q[HINV + 1] * d1 + q[HINV + 2] * d2
    lb = q[HINV + 3] * d1 + q[HINV + 4] * d2
    lc = q[HINV + 5] * d2
    inside = la >= 0.0 and la <= 1.0 and lb >= 0.0 and lb <= 1.0 and lc >= 0.0 and lc <= 1.0
    interior = q[INTERIOR] > 0.5
    if inside != interior:
        return 0
    cut = q[CUTOFF]
    within = True  # strictly on the inner side of every face
    for i in range(6):
        dot = _face_dot(q, i, x0, x1, x2)
        if interior and dot < 0.0:
            return 2
        if not interior and dot <= -cut:
            return 2
        if dot <= 0.0:
            within = False
    if not interior and within:
        return 2
    return 1


def _face_prism(q, m, x0, x1, x2):
    dot = _face_dot(q, m, x0, x1, x2)
    f = FACES + 3 * m
    return dot, dot * q[f], dot * q[f + 1], dot * q[f + 2]


def _nearest_prism(q, x0, x1, x2):
    """RegPrism::find_nearest: over the 12 triangles, the atom's projection on the triangle's
    plane if it falls inside the triangle (RegPrism::inside_tri), else the nearest point of each
    of its edges; the closest candidate wins (the first one on a tie)."""
    distsq = BIG
    n0 = n1 = n2 = 0.0
    for itri in range(12):
        f = FACES + 3 * (itri // 2)
        t = TRI + 3 * itri
        ci = CORNERS + 3 * int(q[t])
        dot = (x0 - q[ci]) * q[f] + (x1 - q[ci + 1]) * q[f + 1] + (x2 - q[ci + 2]) * q[f + 2]
        p0 = x0 - dot * q[f]
        p1 = x1 - dot * q[f + 1]
        p2 = x2 - dot * q[f + 2]
        intri = True
        for e in range(3):  # edges v1->v2, v2->v3, v3->v1
            a = CORNERS + 3 * int(q[t + e])
            b = CORNERS + 3 * int(q[t + (e + 1) % 3])
            e0 = q[b] - q[a]
            e1 = q[b + 1] - q[a + 1]
            e2 = q[b + 2] - q[a + 2]
            v0 = p0 - q[a]
            v1 = p1 - q[a + 1]
            v2 = p2 - q[a + 2]
            if (e1 * v2 - e2 * v1) * q[f] + (e2 * v0 - e0 * v2) * q[f + 1] + (e0 * v1 - e1 * v0) * q[f + 2] < 0.0:
                intri = False
                break
        for cand in range(4):  # the projection, or the edges (i, j), (j, k), (i, k)
            if cand == 0:
                if not intri:
                    continue
                s0, s1, s2 = p0, p1, p2
            else:
                if intri:
                    break
                ia = int(q[t + (1 if cand == 2 else 0)])
                ib = int(q[t + (1 if cand == 1 else 2)])
                s0, s1, s2 = _segment(q, ia, ib, p0, p1, p2)
            r0 = x0 - s0
            r1 = x1 - s1
            r2 = x2 - s2
            rsq = r0 * r0 + r1 * r1 + r2 * r2
            if rsq < distsq:
                distsq = rsq
                n0, n1, n2 = s0, s1, s2
    return _separation(x0, x1, x2, n0, n1, n2)


def _plane_dot(q, x0, x1, x2):
    return (x0 - q[CTR]) * q[FACES] + (x1 - q[CTR + 1]) * q[FACES + 1] + (x2 - q[CTR + 2]) * q[FACES + 2]


def _match_plane(q, x0, x1, x2):
    if (_plane_dot(q, x0, x1, x2) >= 0.0) != (q[INTERIOR] > 0.5):
        return 0
    return 1


def _nearest_plane(q, x0, x1, x2):
    dot = _plane_dot(q, x0, x1, x2)
    if q[INTERIOR] > 0.5:
        return dot, dot * q[FACES], dot * q[FACES + 1], dot * q[FACES + 2]
    dot = -dot
    return dot, -dot * q[FACES], -dot * q[FACES + 1], -dot * q[FACES + 2]


# --- cone (LAMMPS's RegCone): a cylinder's frame; its curved side is the segment between the
# rims of the two ends in the atom's half plane through the axis -------------------------------

def _unframe(axis, along, a1, a2):
    """(x, y, z) of the point ``along`` the axis with (a1, a2) in the other two dimensions."""
    if axis == 0:
        return along, a1, a2
    if axis == 1:
        return a1, along, a2
    return a1, a2, along


def _segment_points(a0, a1, a2, b0, b1, b2, c0, c1, c2):
    """Region::point_on_line_segment: the point of segment a-b nearest c."""
    ba0 = b0 - a0
    ba1 = b1 - a1
    ba2 = b2 - a2
    den = ba0 * ba0 + ba1 * ba1 + ba2 * ba2
    if den == 0.0:  # a zero-radius end's rim-axis segment: LAMMPS's 0/0, a NaN point (no contact)
        return math.nan, math.nan, math.nan
    t = ((c0 - a0) * ba0 + (c1 - a1) * ba1 + (c2 - a2) * ba2) / den
    if t <= 0.0:
        return a0, a1, a2
    if t >= 1.0:
        return b0, b1, b2
    return a0 + t * ba0, a1 + t * ba1, a2 + t * ba2


def _cone_rims(q, axis, del1, del2, r):
    """The rim points (lo end, then hi end) in the atom's half plane, as 6 coordinates."""
    l0, l1, l2 = _unframe(axis, q[LO], q[CTR] + del1 * q[RADIUS] / r, q[CTR + 1] + del2 * q[RADIUS] / r)
    h0, h1, h2 = _unframe(axis, q[HI], q[CTR] + del1 * q[RADHI] / r, q[CTR + 1] + del2 * q[RADHI] / r)
    return l0, l1, l2, h0, h1, h2


def _closer(x0, x1, x2, s0, s1, s2, distsq, n0, n1, n2):
    """RegCone::closest: (s0, s1, s2) replaces the nearest point so far when strictly closer."""
    d0 = x0 - s0
    d1 = x1 - s1
    d2 = x2 - s2
    rsq = d0 * d0 + d1 * d1 + d2 * d2
    if rsq >= distsq:
        return distsq, n0, n1, n2
    return rsq, s0, s1, s2


def _match_cone(q, x0, x1, x2):
    axis, along, p1, p2, del1, del2, r = _cylinder_frame(q, x0, x1, x2)
    radius = q[RADIUS] + (along - q[LO]) * (q[RADHI] - q[RADIUS]) / (q[HI] - q[LO])
    interior = q[INTERIOR] > 0.5
    inside = r <= radius and along >= q[LO] and along <= q[HI]
    if inside != interior:
        return 0
    if interior:
        return 1
    cut = q[CUTOFF]
    if r >= q[MAXRAD] + cut or along <= q[LO] - cut or along >= q[HI] + cut:
        return 2
    if r < radius and along > q[LO] and along < q[HI]:
        return 2
    if r == 0.0:  # on the axis beyond an end: LAMMPS's rims divide by r (NaN), no contact
        return 2
    return 1


def _face_cone(q, m, x0, x1, x2):
    """Contact m of an atom inside: 0 the curved side (none on the axis), 1 and 2 the ends
    (as a cylinder's)."""
    if m > 0:
        return _face_cylinder(q, m, x0, x1, x2)
    axis, along, p1, p2, del1, del2, r = _cylinder_frame(q, x0, x1, x2)
    if r <= 0.0:
        return BIG, 0.0, 0.0, 0.0
    l0, l1, l2, h0, h1, h2 = _cone_rims(q, axis, del1, del2, r)
    s0, s1, s2 = _segment_points(l0, l1, l2, h0, h1, h2, x0, x1, x2)
    return _separation(x0, x1, x2, s0, s1, s2)


def _nearest_cone(q, x0, x1, x2):
    """RegCone::surface_exterior: the nearest of the curved side, the lo end and the hi end
    (segments rim-rim, lo rim-axis, hi rim-axis of the half plane), first one on a tie."""
    axis, along, p1, p2, del1, del2, r = _cylinder_frame(q, x0, x1, x2)
    l0, l1, l2, h0, h1, h2 = _cone_rims(q, axis, del1, del2, r)
    a0, a1, a2 = _unframe(axis, q[LO], q[CTR], q[CTR + 1])
    b0, b1, b2 = _unframe(axis, q[HI], q[CTR], q[CTR + 1])
    s0, s1, s2 = _segment_points(l0, l1, l2, h0, h1, h2, x0, x1, x2)
    d, n0, n1, n2 = _closer(x0, x1, x2, s0, s1, s2, BIG, 0.0, 0.0, 0.0)
    s0, s1, s2 = _segment_points(l0, l1, l2, a0, a1, a2, x0, x1, x2)
    d, n0, n1, n2 = _closer(x0, x1, x2, s0, s1, s2, d, n0, n1, n2)
    s0, s1, s2 = _segment_points(h0, h1, h2, b0, b1, b2, x0, x1, x2)
    d, n0, n1, n2 = _closer(x0, x1, x2, s0, s1, s2, d, n0, n1, n2)
    return _separation(x0, x1, x2, n0, n1, n2)


CONE_HELPERS = (_unframe, _segment_points, _cone_rims, _closer)
for _fn in CONE_HELPERS + (_match_cone, _face_cone, _nearest_cone):
    register_jitable(_fn)


# (match, face, nearest) of each shape, and the helpers they call (dependency order)
SHAPE_PARTS = {BLOCK: (_match_block, _face_block, _nearest_block),
               SPHERE: (_match_sphere, _face_none, _nearest_sphere),
               CYLINDER: (_match_cylinder, _face_cylinder, _nearest_cylinder),
               PRISM: (_match_prism, _face_prism, _nearest_prism),
               PLANE: (_match_plane, _face_none, _nearest_plane)}
HELPERS = (wall_terms, _terms, _contact, _face_dot, _cylinder_frame, _segment, _separation, _plane_dot)
SHAPE_PARTS[CONE] = (_match_cone, _face_cone, _nearest_cone)
HELPERS += CONE_HELPERS + (_face_cylinder,)  # the cone's face calls the cylinder's for its ends
register_jitable(_plane_dot)
for _parts in SHAPE_PARTS.values():
    for _fn in _parts:
        register_jitable(_fn)


def _match(q, x0, x1, x2):
    shape = int(q[SHAPE])
    if shape == CONE:
        return _match_cone(q, x0, x1, x2)
    if shape == BLOCK:
        return _match_block(q, x0, x1, x2)
    if shape == SPHERE:
        return _match_sphere(q, x0, x1, x2)
    if shape == CYLINDER:
        return _match_cylinder(q, x0, x1, x2)
    if shape == PRISM:
        return _match_prism(q, x0, x1, x2)
    return _match_plane(q, x0, x1, x2)


def _face(q, m, x0, x1, x2):
    shape = int(q[SHAPE])
    if shape == CONE:
        return _face_cone(q, m, x0, x1, x2)
    if shape == BLOCK:
        return _face_block(q, m, x0, x1, x2)
    if shape == CYLINDER:
        return _face_cylinder(q, m, x0, x1, x2)
    if shape == PRISM:
        return _face_prism(q, m, x0, x1, x2)
    return _face_none(q, m, x0, x1, x2)


def _nearest(q, x0, x1, x2):
    shape = int(q[SHAPE])
    if shape == CONE:
        return _nearest_cone(q, x0, x1, x2)
    if shape == BLOCK:
        return _nearest_block(q, x0, x1, x2)
    if shape == SPHERE:
        return _nearest_sphere(q, x0, x1, x2)
    if shape == CYLINDER:
        return _nearest_cylinder(q, x0, x1, x2)
    if shape == PRISM:
        return _nearest_prism(q, x0, x1, x2)
    return _nearest_plane(q, x0, x1, x2)


def _ncontacts(q):
    """How many surfaces an atom may touch at once: the faces of a block or prism and the
    curved side and ends of a cylinder or cone from inside; one from outside (its nearest point)."""
    shape = int(q[SHAPE])
    if q[INTERIOR] > 0.5 and (shape == BLOCK or shape == PRISM):
        return 6
    if q[INTERIOR] > 0.5 and (shape == CYLINDER or shape == CONE):
        return 3
    return 1


for _fn in (_match, _face, _nearest, _ncontacts):
    register_jitable(_fn)


def region_wall_atom(q, x0, x1, x2):
    """(fx, fy, fz, energy, bad) on an atom at (x0, x1, x2): the sum over its contacts with the
    region surface within the cutoff; bad = 1 when the atom is on the wrong side of the
    surface or on it (LAMMPS's error). On the host _match, _face and _nearest dispatch on the
    shape; the device binds them to one shape's functions (a kernel a shape)."""
    state = _match(q, x0, x1, x2)
    if state == 0:
        return 0.0, 0.0, 0.0, 0.0, 1.0
    fx = fy = fz = e = bad = 0.0
    if state == 2:
        return fx, fy, fz, e, bad
    cut = q[CUTOFF]
    n = _ncontacts(q)
    # the one contact of the single-contact cases is found before the loop, so the loop body
    # (unrolled by the compiler) stays small
    r1, dx1, dy1, dz1 = (BIG, 0.0, 0.0, 0.0) if n > 1 else _nearest(q, x0, x1, x2)
    for m in range(n):
        if n > 1:
            r, dx, dy, dz = _face(q, m, x0, x1, x2)
        else:
            r, dx, dy, dz = r1, dx1, dy1, dz1
        if not r < cut:  # also a NaN distance (LAMMPS's test is r < cutoff)
            continue
        if r <= 0.0:
            bad = 1.0
            continue
        a, b, c, en = _contact(q, r, dx, dy, dz)
        fx += a
        fy += b
        fz += c
        e += en
    return fx, fy, fz, e, bad


register_jitable(region_wall_atom)


def region_parameters(shape, interior, style, cutoff, coeff, lo=(0.0, 0.0, 0.0), hi=(0.0, 0.0, 0.0),
                      center=(0.0, 0.0, 0.0), radius=0.0, axis=0, tilt=(0.0, 0.0, 0.0), hinv=None, normal=None):
    """The float64 ``q`` of one region wall. block: lo, hi; sphere: center, radius; cylinder:
    axis, center = (c1, c2) in the other two dimensions in order, radius, lo/hi along the axis
    (lo[0], hi[0]); prism: lo, hi, tilt (xy, xz, yz) and its h^-1 (3 x 3, as RegPrism's); plane:
    center = its point, its unit normal."""
    q = np.zeros(NPARAM)
    q[SHAPE], q[INTERIOR] = shape, 1.0 if interior else 0.0
    q[LO:LO + 3], q[HI:HI + 3] = lo, hi
    q[CTR:CTR + len(center)] = center
    q[RADIUS], q[AXIS] = radius, axis
    q[STYLE], q[CUTOFF] = style, cutoff
    q[COEFF:COEFF + NCOEFF] = coeff
    if shape == PRISM:
        corners, faces = prism_geometry(lo, hi, *tilt)
        q[CORNERS:CORNERS + 24] = corners.ravel()
        q[FACES:FACES + 18] = faces.ravel()
        q[TRI:TRI + 36] = np.array(_PRISM_TRI, dtype=np.float64).ravel()
        q[HINV:HINV + 6] = (hinv[0][0], hinv[0][1], hinv[0][2], hinv[1][1], hinv[1][2], hinv[2][2])
    if shape == PLANE:
        q[FACES:FACES + 3] = normal
    return q


@njit(cache=True)
def region_wall_host(x, f, mask, bit, q, out, slot):
    """Host loop (storage order): f += the wall force; out[slot] = energy, out[slot+1:slot+4] =
    force on the wall (minus the sum added), out[slot+4] = atoms outside or on the surface."""
    e = 0.0
    g0 = 0.0
    g1 = 0.0
    g2 = 0.0
    bad = 0.0
    for i in range(x.shape[0]):
        if (mask[i] & bit) == 0:
            continue
        fx, fy, fz, ei, b = region_wall_atom(q, x[i, 0], x[i, 1], x[i, 2])
        f[i, 0] += fx
        f[i, 1] += fy
        f[i, 2] += fz
        e += ei
        g0 -= fx
        g1 -= fy
        g2 -= fz
        bad += b
    out[slot] = e
    out[slot + 1] = g0
    out[slot + 2] = g1
    out[slot + 3] = g2
    out[slot + 4] = bad
