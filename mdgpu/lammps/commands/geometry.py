"""Lattice, regions, the box and atom creation."""
from __future__ import annotations

import math

import numpy as np

from ... import memory
from ...errors import MdgpuError, NotSupportedError
from ...state import State
from ..lattice import Lattice
from ..min_output import fmt_number
from ..region import BlockRegion, CylinderRegion, PlaneRegion, PrismRegion, SphereRegion
from .region_shapes import RegionShapes
from .common import _check_args, _finite, _int


def box_words(box) -> str:
    """LAMMPS's "orthogonal box = (lo) to (hi)" / "triclinic box = ... with tilt (...)"."""
    lo, hi = box.lo, box.hi
    text = (f"{'triclinic' if box.triclinic else 'orthogonal'} box = ({lo[0]:.8g} {lo[1]:.8g} {lo[2]:.8g}) to "
            f"({hi[0]:.8g} {hi[1]:.8g} {hi[2]:.8g})")
    if box.triclinic:
        text += f" with tilt ({box.xy:.8g} {box.xz:.8g} {box.yz:.8g})"
    return text


class GeometryCommands(RegionShapes):
    def cmd_lattice(self, args):
        lj = getattr(self.sim.units, "name", "lj") == "lj"
        self.lattice = Lattice.from_args(args, dimension=self.sim.dimension, lj=lj)
        self.sim.lattice = self.lattice  # thermo xlat/ylat/zlat read its spacings
        if self.lattice.style != "none":  # LAMMPS prints nothing for style none
            s = self.lattice.spacing
            self.out.print(f"Lattice spacing in x,y,z = {s[0]:.8g} {s[1]:.8g} {s[2]:.8g}")

    def _lattice_scale(self, what):
        """The spacings ``units lattice`` multiplies by; LAMMPS's default lattice is none 1.0."""
        if self.lattice is None:
            self.lattice = Lattice("none", 1.0)
        return self.lattice.spacing

    def _region_options(self, args):
        units, inside = "lattice", True
        k = 0
        while k < len(args):
            if args[k] == "units" and k + 1 < len(args) and args[k + 1] in ("lattice", "box"):
                units = args[k + 1]
            elif args[k] == "side" and k + 1 < len(args) and args[k + 1] in ("in", "out"):
                inside = args[k + 1] == "in"
            elif args[k] in ("move", "rotate", "open"):
                raise NotSupportedError(f"region keyword {args[k]} is not supported by mdgpu")
            else:
                raise MdgpuError(f"unknown or incomplete region keyword {args[k]}")
            k += 2
        return units, inside

    def _region_value(self, word, d, units, side=None, what="region bound"):
        """A coordinate along dimension d in box units; INF/-INF/EDGE where LAMMPS allows them."""
        if side is not None and word in ("INF", "-INF"):
            return -math.inf if side == 0 else math.inf
        if side is not None and word == "EDGE":
            st = self._need_box()
            return st.box.lo[d] if side == 0 else st.box.hi[d]
        scale = 1.0 if units == "box" else self._lattice_scale("region")[d]
        return _finite(word, what) * scale

    def cmd_region(self, args):
        _check_args(args, 2, "region ID block|sphere|cylinder ...")
        rid, style = args[0], args[1]
        if style == "delete":
            if rid not in self.regions:
                raise MdgpuError(f"region {rid} does not exist")
            del self.regions[rid]
            return
        if style not in ("block", "sphere", "cylinder", "prism", "plane") + tuple(self.REGION_SHAPES):
            raise NotSupportedError(f"region style {style} is not supported by mdgpu (block, sphere, cylinder, prism, "
                                    "plane, cone, ellipsoid, union, intersect)")
        if rid in self.regions:
            raise MdgpuError(f"region ID {rid} is already in use")
        if style in self.REGION_SHAPES:
            self.regions[rid] = getattr(self, self.REGION_SHAPES[style])(rid, args)
        elif style == "prism":
            self._region_prism(rid, args)
        elif style == "plane":
            self._region_plane(rid, args)
        elif style == "block":
            _check_args(args, 8, "region ID block xlo xhi ylo yhi zlo zhi")
            units, inside = self._region_options(args[8:])
            lo, hi = [], []
            for d in range(3):
                a = self._region_value(args[2 + 2 * d], d, units, side=0)
                b = self._region_value(args[3 + 2 * d], d, units, side=1)
                if a > b:
                    raise MdgpuError(f"region block has lower bound {a:g} above upper bound {b:g}")
                lo.append(a)
                hi.append(b)
            self.regions[rid] = BlockRegion(rid, lo, hi, inside)
        elif style == "sphere":
            _check_args(args, 6, "region ID sphere x y z radius")
            units, inside = self._region_options(args[6:])
            center = [self._region_value(args[2 + d], d, units, what="sphere centre") for d in range(3)]
            radius = self._region_value(args[5], 0, units, what="sphere radius")
            if radius < 0.0:
                raise MdgpuError(f"sphere radius must not be negative, got {args[5]}")
            self.regions[rid] = SphereRegion(rid, center, radius, inside)
        else:
            _check_args(args, 8, "region ID cylinder x|y|z c1 c2 radius lo hi")
            if args[2] not in ("x", "y", "z"):
                raise MdgpuError(f"cylinder axis must be x, y or z, got {args[2]!r}")
            axis = "xyz".index(args[2])
            others = [d for d in range(3) if d != axis]
            units, inside = self._region_options(args[8:])
            c1 = self._region_value(args[3], others[0], units, what="cylinder centre")
            c2 = self._region_value(args[4], others[1], units, what="cylinder centre")
            radius = self._region_value(args[5], others[0], units, what="cylinder radius")
            if radius < 0.0:
                raise MdgpuError(f"cylinder radius must not be negative, got {args[5]}")
            lo = self._region_value(args[6], axis, units, side=0)
            hi = self._region_value(args[7], axis, units, side=1)
            if lo > hi:
                raise MdgpuError(f"cylinder has lower bound {lo:g} above upper bound {hi:g}")
            self.regions[rid] = CylinderRegion(rid, axis, c1, c2, radius, lo, hi, inside)

    def _region_prism(self, rid, args):
        """``region ID prism xlo xhi ylo yhi zlo zhi xy xz yz``: tilts scale with the x, x and
        y lattice spacings under ``units lattice``, as LAMMPS's."""
        _check_args(args, 11, "region ID prism xlo xhi ylo yhi zlo zhi xy xz yz")
        if self.sim.state is None and any(a in ("INF", "-INF", "EDGE") for a in args[2:8]):
            raise MdgpuError("Cannot use region INF or EDGE when box does not exist")
        units, inside = self._region_options(args[11:])
        lo, hi = [], []
        for d in range(3):
            lo.append(self._region_value(args[2 + 2 * d], d, units, side=0))
            hi.append(self._region_value(args[3 + 2 * d], d, units, side=1))
        for d in range(3):
            if lo[d] >= hi[d]:
                n = "xyz"[d]
                raise MdgpuError(f"Illegal region prism {n}lo: {fmt_number(lo[d])} >= {n}hi: {fmt_number(hi[d])}")
        scale = np.ones(3) if units == "box" else self._lattice_scale("region")
        tilt = (_finite(args[8], "prism xy") * scale[0], _finite(args[9], "prism xz") * scale[0],
                _finite(args[10], "prism yz") * scale[1])
        self.regions[rid] = PrismRegion(rid, lo, hi, tilt, inside)

    def _region_plane(self, rid, args):
        """``region ID plane px py pz nx ny nz``: point and normal both scale with the lattice
        spacings under ``units lattice``, as LAMMPS's RegPlane."""
        _check_args(args, 8, "region ID plane px py pz nx ny nz")
        units, inside = self._region_options(args[8:])
        point = [self._region_value(args[2 + d], d, units, what="plane point") for d in range(3)]
        normal = [self._region_value(args[5 + d], d, units, what="plane normal") for d in range(3)]
        if normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2] == 0.0:
            raise MdgpuError("Illegal region plane normal vector: " + " ".join(fmt_number(c) for c in normal))
        self.regions[rid] = PlaneRegion(rid, point, normal, inside)

    def _region(self, rid):
        if rid not in self.regions:
            raise MdgpuError(f"region {rid} does not exist")
        return self.regions[rid]

    def cmd_create_box(self, args):
        _check_args(args, 2, "create_box NTYPES REGION")
        if self.sim.state is not None:
            raise MdgpuError("the simulation box is already defined")
        ntypes = _int(args[0], "number of atom types")
        if ntypes < 1:
            raise MdgpuError(f"number of atom types must be at least 1, got {ntypes}")
        # per-type tables are (ntypes+1)^2: refuse a count whose tables cannot fit now
        memory.check(f"create_box with {ntypes} atom types (per-type tables)", memory.type_table_bytes(ntypes),
                     memory.backend_limit(self.sim.backend))
        if len(args) > 2:
            raise NotSupportedError(f"create_box keyword {args[2]} is not supported by mdgpu")
        if self.sim.dimension == 2 and getattr(self, "boundary", (("p", "p"),) * 3)[2][0] != "p":
            raise MdgpuError("Cannot run 2d simulation with nonperiodic Z dimension")
        reg = self._region(args[1])
        tilt = None
        if isinstance(reg, PrismRegion):
            lo, hi, tilt = reg.lo, reg.hi, (reg.xy, reg.xz, reg.yz)
        else:
            lo, hi = reg.extent
        if not reg.inside:
            raise MdgpuError("Create_box region does not support a bounding box")
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            raise MdgpuError("create_box needs a finite block region with side in")
        if np.any(hi - lo <= 0.0):
            raise MdgpuError("create_box region has zero volume")
        box = self._new_box(lo, hi, "Create_box region", tilt=tilt)
        self.sim.state = State(box=box, ntypes=ntypes)
        self._box_created()
        self.out.print(f"Created {box_words(box)}")
        self._print_skew_warning()
        self.out.print("  1 by 1 by 1 MPI processor grid")

    def cmd_create_atoms(self, args):
        _check_args(args, 2, "create_atoms TYPE box|region ID|single X Y Z")
        st = self._need_box()
        atype = _int(args[0], "atom type")
        if not 1 <= atype <= st.ntypes:
            raise MdgpuError(f"atom type {atype} is out of range 1-{st.ntypes}")
        style = args[1]
        k = 2
        region = None
        single = None
        random = None
        if style == "random":
            _check_args(args, 5, "create_atoms TYPE random N SEED REGION-ID|NULL")
            nrand = _int(args[2], "number of atoms")
            seed = _int(args[3], "random seed")
            if nrand < 0:
                raise MdgpuError(f"number of atoms must not be negative, got {nrand}")
            if seed <= 0:
                raise MdgpuError(f"seed must be a positive integer, got {seed}")
            region = None if args[4] == "NULL" else self._region(args[4])
            random = (nrand, seed)
            k = 5
        elif style == "region":
            _check_args(args, 3, "create_atoms TYPE region ID")
            region = self._region(args[2])
            k = 3
        elif style == "single":
            _check_args(args, 5, "create_atoms TYPE single X Y Z")
            single = [_finite(a, "atom coordinate") for a in args[2:5]]
            if st.box.dimension == 2 and single[2] != 0.0:
                raise MdgpuError("Create_atoms single for 2d simulation requires z coord = 0.0")
            k = 5
        elif style != "box":
            if style == "mesh":
                raise NotSupportedError(f"create_atoms style {style} is not supported by mdgpu")
            raise MdgpuError(f"unknown create_atoms style {style}")
        basis_types = {}
        units = "lattice"
        overlap, maxtry = None, 10
        while k < len(args):
            if random is not None and args[k] in ("overlap", "maxtry"):
                _check_args(args[k:], 2, f"{args[k]} VALUE")
                if args[k] == "overlap":
                    overlap = _finite(args[k + 1], "overlap distance")
                    if overlap <= 0.0:
                        raise MdgpuError(f"overlap distance must be positive, got {args[k + 1]}")
                else:
                    maxtry = _int(args[k + 1], "maxtry")
                    if maxtry <= 0:
                        raise MdgpuError(f"maxtry must be a positive integer, got {args[k + 1]}")
                k += 2
                continue
            if args[k] == "basis":
                _check_args(args[k:], 3, "basis M ITYPE")
                m = _int(args[k + 1], "basis index")
                t = _int(args[k + 2], "basis atom type")
                if not 1 <= t <= st.ntypes:
                    raise MdgpuError(f"atom type {t} is out of range 1-{st.ntypes}")
                basis_types[m] = t
                k += 3
            elif args[k] == "units":
                _check_args(args[k:], 2, "units box|lattice")
                if args[k + 1] not in ("box", "lattice"):
                    raise MdgpuError(f"expected box or lattice, got {args[k + 1]!r}")
                units = args[k + 1]
                k += 2
            elif args[k] in ("remap", "var", "set", "rotate", "mol", "overlap", "maxtry", "ratio", "subset"):
                raise NotSupportedError(f"create_atoms keyword {args[k]} is not supported by mdgpu")
            else:
                raise MdgpuError(f"unknown create_atoms keyword {args[k]}")
        box = st.box
        if random is not None:
            if box.triclinic:
                raise NotSupportedError("create_atoms random in a triclinic box is not supported by mdgpu")
            memory.check(f"create_atoms random {random[0]}", (st.natoms + random[0]) * memory.STATE_PER_ATOM * 2,
                         memory.backend_limit(self.sim.backend))
            if overlap is not None and units == "lattice":
                overlap *= self._lattice_scale("create_atoms overlap")[0]  # as LAMMPS: x spacing
            self._create_random(st, atype, random[0], random[1], region, overlap, maxtry)
            return
        if single is not None:
            pos = np.array(single)
            if units == "lattice":
                pos = pos * self._lattice_scale("create_atoms single")
            inbox = box.x2lamda(pos[None, :])[0] if box.triclinic else pos
            if np.any(inbox < (0.0 if box.triclinic else box.lo)) or np.any(inbox >= (1.0 if box.triclinic else box.hi)):
                raise MdgpuError(f"atom position ({' '.join(f'{p:g}' for p in pos)}) is outside the box")
            st.add_atoms(pos[None, :], atype)
            self.out.print("Created 1 atoms")
            return
        if self.lattice is None or self.lattice.style == "none":
            raise MdgpuError("cannot create atoms with an undefined lattice (lattice none)")
        nb = len(self.lattice.basis)
        for m in basis_types:
            if not 1 <= m <= nb:
                raise MdgpuError(f"basis index {m} is out of range 1-{nb}")
        blo, bhi = box.bounds
        npoints = self.lattice.count_in(blo, bhi)
        memory.check(f"create_atoms on {npoints:.4g} lattice points",
                     memory.lattice_bytes(npoints) + st.natoms * memory.STATE_PER_ATOM,
                     memory.backend_limit(self.sim.backend))
        pos, bidx = self.lattice.points_in(blo, bhi)
        # Points exactly on an upper periodic face duplicate the lower face: LAMMPS shrinks
        # the accepted interval by a relative 1e-6 of the box length at both ends (in lamda
        # coordinates for a triclinic box, where 1e-6 is already relative).
        per = np.asarray(box.periodic, dtype=bool)
        if box.triclinic:
            eps = np.where(per, 1.0e-6, 0.0)
            lam = box.x2lamda(pos)
            keep = np.all((lam >= -eps) & (lam < 1.0 - 2.0 * eps), axis=1)
        else:
            eps = np.where(per, box.lengths * 1.0e-6, 0.0)
            lo = box.lo - eps
            hi = box.hi - 2.0 * eps
            keep = np.all((pos >= lo) & (pos < hi), axis=1)
        if box.dimension == 2:
            keep &= pos[:, 2] == 0.0  # one layer of lattice cells in 2-D, at z = 0
        if region is not None:
            keep &= region.contains(pos)
        pos, bidx = pos[keep], bidx[keep]
        types = np.full(len(pos), atype, dtype=np.int32)
        for m, t in basis_types.items():
            types[bidx == m - 1] = t
        before = st.natoms
        # Keep creation order; runs of one type are appended together.
        if len(pos):
            cuts = np.flatnonzero(np.diff(types)) + 1
            for chunk_pos, chunk_t in zip(np.split(pos, cuts), np.split(types, cuts)):
                st.add_atoms(chunk_pos, int(chunk_t[0]))
        self.out.print(f"Created {st.natoms - before} atoms\n  using lattice units in {box_words(box)}")

    def _create_random(self, st, atype, nrand, seed, region, overlap, maxtry):
        """LAMMPS's random insertion: RanPark(seed) warmed up, uniform points in the region's
        bounding box within the box, up to ``maxtry`` tries per atom against the overlap."""
        from ..random_park import new_state, uniform
        box = st.box
        lo, hi = box.lo.copy(), box.hi.copy()
        if region is not None:
            rlo, rhi = region.extent
            if region.inside:
                lo, hi = np.maximum(lo, rlo), np.minimum(hi, rhi)
        rng = new_state(seed)
        for _ in range(30):
            uniform(rng)
        L = box.lengths
        placed = [st.x] if st.natoms else []
        new = []
        failed = 0
        odsq = overlap * overlap if overlap is not None else None
        for _ in range(nrand):
            ok = False
            for _try in range(maxtry):
                p = np.array([lo[d] + uniform(rng) * (hi[d] - lo[d]) for d in range(3)])
                if box.dimension == 2:
                    p[2] = 0.0  # the z number is still drawn, as LAMMPS
                if region is not None and not region.contains(p)[0]:
                    continue
                if odsq is not None:
                    others = np.concatenate(placed + ([np.array(new)] if new else [])) if (placed or new) else None
                    if others is not None and len(others):
                        dd = others - p
                        dd -= np.round(dd / L) * L * np.array(box.periodic)  # minimum image where periodic
                        if ((dd * dd).sum(axis=1) < odsq).any():
                            continue
                ok = True
                break
            if not ok:
                failed += 1
                continue
            if np.all(p >= box.lo) and np.all(p < box.hi):
                new.append(p)
        if new:
            st.add_atoms(np.array(new), atype)
        self.out.print(f"Created {len(new)} atoms")
        if failed:
            self.out.print(f"WARNING: create_atoms random: only {len(new)} of {nrand} atoms could be "
                           f"placed ({failed} gave up after {maxtry} tries)")

    def cmd_displace_atoms(self, args):
        _check_args(args, 5, "displace_atoms GROUP move DX DY DZ | random DX DY DZ SEED")
        st = self._need_box()
        sel = st.in_group(self._group(args[0]))
        style = args[1]
        if style not in ("move", "random"):
            if style in ("ramp", "rotate"):
                raise NotSupportedError(f"displace_atoms style {style} is not supported by mdgpu")
            raise MdgpuError(f"unknown displace_atoms style {style}")
        nfixed = 5 if style == "move" else 6
        _check_args(args, nfixed, "displace_atoms GROUP random DX DY DZ SEED")
        units = "lattice"
        k = nfixed
        while k < len(args):
            if args[k] == "units" and k + 1 < len(args) and args[k + 1] in ("box", "lattice"):
                units = args[k + 1]
                k += 2
            else:
                raise MdgpuError(f"unknown or incomplete displace_atoms keyword {args[k]}")
        scale = np.ones(3) if units == "box" else self._lattice_scale("displace_atoms")
        d = np.array([_finite(a, "displacement") for a in args[2:5]]) * scale
        if style == "move":
            st.x[sel] += d
        else:
            from ..random_park import random_triples_geom
            seed = _int(args[5], "random seed")
            if seed <= 0:
                raise MdgpuError(f"seed must be a positive integer, got {seed}")
            # Per-atom generator seeded by the atom's coordinates, as LAMMPS.
            st.x[sel] += d * 2.0 * random_triples_geom(st.x[sel], seed, False)
        st.wrap()
        if st.box.triclinic:
            # LAMMPS migrates the atoms in lamda coordinates after its remap: a second round
            # trip, which moves positions by rounding (and velocity loop geom hashes them)
            st.x = st.box.lamda2x(st.box.x2lamda(st.x))
