"""``change_box`` (LAMMPS's ChangeBox, the common subset) and the obsolete ``box`` command.

change_box GROUP op ... [units lattice|box]: ops run in order, each printing the new box as
LAMMPS does. ``x|y|z final lo hi | delta dlo dhi | scale f``, ``xy|xz|yz final t | delta dt``
(triclinic boxes only), ``boundary x y z``, ``ortho``, ``triclinic``, ``set`` (remember the box
``remap`` maps from) and ``remap`` (atoms of GROUP keep their fractional coordinates in the box
remembered by the last set/remap, or the box before the command). Lengths are in lattice
spacings unless ``units box`` (x spacing for xy and xz, y for yz). Atoms are wrapped into the
box before and after, as LAMMPS's pbc() and remap().
"""
from __future__ import annotations

import numpy as np

from ...domain import check_tilt, outside, reset_box, set_initial_box
from ...errors import MdgpuError, NotSupportedError
from .common import _finite
from .geometry import box_words

DIMS = {"x": 0, "y": 1, "z": 2}
TILTS = {"xy": 0, "xz": 0, "yz": 1}  # tilt -> the dimension whose lattice spacing scales it
OPTION_WORDS = ("units",)


def _missing(what):
    return MdgpuError(f"Illegal change_box {what} command: missing argument(s)")


def _parse_ops(args, dimension):
    """(ops, units): ops as (kind, ...) tuples in script order, LAMMPS's parse errors."""
    ops = []
    k = 0
    while k < len(args) and args[k] not in OPTION_WORDS:
        w = args[k]
        if w in DIMS:
            if k + 1 >= len(args):
                raise _missing(w)
            flavor = args[k + 1]
            if flavor in ("final", "delta"):
                if k + 3 >= len(args):
                    raise _missing(f"{w} {flavor}")
                a, b = _finite(args[k + 2], "change_box bound"), _finite(args[k + 3], "change_box bound")
                ops.append(("xyz", DIMS[w], flavor, a, b))
                k += 4
            elif flavor == "scale":
                if k + 2 >= len(args):
                    raise _missing(f"{w} {flavor}")
                ops.append(("xyz", DIMS[w], flavor, _finite(args[k + 2], "change_box scale"), None))
                k += 3
            elif flavor == "volume":
                raise NotSupportedError("change_box volume is not supported by mdgpu")
            else:
                raise MdgpuError(f"Unknown change_box {w} argument: {flavor}")
            if dimension == 2 and w == "z":
                raise MdgpuError("Cannot change_box in z dimension for 2d simulation")
        elif w in TILTS:
            if k + 1 >= len(args):
                raise _missing(w)
            flavor = args[k + 1]
            if flavor not in ("final", "delta"):
                raise MdgpuError(f"Unknown change_box {w} argument: {flavor}")
            if k + 2 >= len(args):
                raise _missing(f"{w} {flavor}")
            ops.append(("tilt", w, flavor, _finite(args[k + 2], "change_box tilt"), None))
            if dimension == 2 and w in ("xz", "yz"):
                raise MdgpuError("Cannot change_box in xz or yz for 2d simulation")
            k += 3
        elif w == "boundary":
            if k + 3 >= len(args):
                raise _missing("boundary")
            ops.append(("boundary", tuple(args[k + 1:k + 4])))
            k += 4
        elif w in ("ortho", "triclinic", "set", "remap"):
            ops.append((w,))
            k += 1
        else:
            raise MdgpuError(f"Unknown change_box keyword: {w}")
    units = "lattice"
    while k < len(args):
        if args[k] != "units":
            raise MdgpuError(f"Unknown change_box keyword: {args[k]}")
        if k + 1 >= len(args):
            raise _missing("units")
        if args[k + 1] not in ("box", "lattice"):
            raise MdgpuError(f"Invalid change_box units argument: {args[k + 1]}")
        units = args[k + 1]
        k += 2
    return ops, units


def _boundary_styles(words):
    """Per dimension (lo, hi) styles from boundary words (p, f, s, m or two of them)."""
    out = []
    for w in words:
        if len(w) not in (1, 2) or any(c not in "pfsm" for c in w):
            raise MdgpuError(f"Unknown boundary keyword: {w}")
        lo, hi = (w, w) if len(w) == 1 else (w[0], w[1])
        if (lo == "p") != (hi == "p"):
            raise MdgpuError("Both sides of boundary must be periodic")
        out.append((lo, hi))
    return tuple(out)


class ChangeBoxCommands:
    def cmd_change_box(self, args):
        if self.sim.state is None:
            raise MdgpuError("Change_box command before simulation box is defined")
        if len(args) < 2:
            raise MdgpuError("Illegal change_box command: missing argument(s)")
        st = self.sim.state
        if not self.sim.groups.exists(args[0]):
            raise MdgpuError(f"Group ID {args[0]} requested by change_box does not exist")
        sel = st.in_group(self._group(args[0]))
        ops, units = _parse_ops(args[1:], st.box.dimension)
        scale = np.ones(3) if units == "box" else self._lattice_scale("change_box")
        self.out.print("Changing box ...")
        self.sim.backend.sync_to_host(st)
        box = st.box
        natoms = st.natoms
        st.wrap()
        reset_box(box, st.x)
        saved = (np.array(box.lo, dtype=np.float64), box.h_inv)

        def settle():
            if np.any(np.asarray(box.hi) <= np.asarray(box.lo)):
                raise MdgpuError("Box bounds are invalid or missing")
            set_initial_box(box)
            warning = check_tilt(box)
            if warning:
                self.out.print(warning)

        for op in ops:
            kind = op[0]
            if kind == "xyz":
                _, d, flavor, a, b = op
                lo, hi = np.array(box.lo, dtype=np.float64), np.array(box.hi, dtype=np.float64)
                if flavor == "final":
                    lo[d], hi[d] = scale[d] * a, scale[d] * b
                elif flavor == "delta":
                    lo[d] += scale[d] * a
                    hi[d] += scale[d] * b
                else:
                    mid = 0.5 * (lo[d] + hi[d])
                    lo[d], hi[d] = mid + a * (lo[d] - mid), mid + a * (hi[d] - mid)
                box.lo, box.hi = lo, hi
                settle()
                self.out.print("  " + box_words(box))
            elif kind == "tilt":
                _, name, flavor, t, _ = op
                if not box.triclinic:
                    raise MdgpuError("Cannot change box tilt factors for orthogonal box")
                t *= scale[TILTS[name]]
                setattr(box, name, t if flavor == "final" else getattr(box, name) + t)
                settle()
                self.out.print("  " + box_words(box))
            elif kind == "boundary":
                bnd = _boundary_styles(op[1])
                if box.dimension == 2 and bnd[2][0] != "p":
                    raise MdgpuError("Cannot change box z boundary to non-periodic for a 2d simulation")
                box.boundary = bnd
                box.periodic = tuple(b[0] == "p" for b in bnd)
                for d in range(3):
                    if not box.periodic[d]:
                        st.image[:, d] = 0  # LAMMPS clears image flags of non-periodic dimensions
                settle()
            elif kind in ("ortho", "triclinic"):
                if kind == "ortho" and (box.xy != 0.0 or box.xz != 0.0 or box.yz != 0.0):
                    raise MdgpuError("Cannot change box to orthogonal when tilt is non-zero")
                if self.sim.dumps:
                    raise MdgpuError("Cannot change box ortho/triclinic with dumps defined")
                box.triclinic = kind == "triclinic"
                settle()
                self.out.print("  " + box_words(box))
            elif kind == "set":
                saved = (np.array(box.lo, dtype=np.float64), box.h_inv)
            else:  # remap: fractional coordinates in the saved box, positions in the new one
                lo0, hinv = saved
                x = st.x[sel]
                d0, d1, d2 = x[:, 0] - lo0[0], x[:, 1] - lo0[1], x[:, 2] - lo0[2]
                lam = np.empty_like(x)
                lam[:, 0] = hinv[0] * d0 + hinv[5] * d1 + hinv[4] * d2
                lam[:, 1] = hinv[1] * d1 + hinv[3] * d2
                lam[:, 2] = hinv[2] * d2
                st.x[sel] = box.lamda2x(lam)
                saved = (np.array(box.lo, dtype=np.float64), box.h_inv)
        reset_box(box, st.x)
        st.wrap()
        lost = outside(box, st.x)
        if lost.any():
            st.remove(lost)
            self.out.print(f"WARNING: Lost atoms via change_box: original {natoms} current {st.natoms}")
        self.sim.backend.sync_from_host(st)

    def cmd_box(self, args):
        # Current LAMMPS removed the command (any tilt is allowed) and only says so.
        self.out.print("\nThe 'box' command has been removed and will be ignored\n")
