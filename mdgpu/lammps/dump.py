"""Trajectory writers in LAMMPS's ``dump atom``, ``dump custom`` and ``dump dcd`` formats."""
from __future__ import annotations

import os
import struct
import time

import numpy as np

from ..errors import MdgpuError

CUSTOM_FIELDS = ("id", "type", "mass", "x", "y", "z", "xs", "ys", "zs", "xu", "yu", "zu",
                 "ix", "iy", "iz", "vx", "vy", "vz", "fx", "fy", "fz")
INT_FIELDS = {"id", "type", "ix", "iy", "iz"}


class Dump:
    """Base: ``every`` steps to ``path``; ``sort_id`` orders atoms by id (dump_modify sort id)."""

    style = "base"

    def __init__(self, dump_id, every, path, protect=()):
        if every <= 0:
            raise MdgpuError(f"dump interval must be a positive integer, got {every}")
        for p in protect:
            if os.path.exists(path) and os.path.samefile(path, p):
                raise MdgpuError(f"dump file {path} is an input file; refusing to overwrite it")
        self.id, self.every, self.path = dump_id, every, path
        self.sort_id = False
        self.bit = 1  # group mask bit (1 = all)
        self.last_step = None
        self._fp = None

    def due(self, step: int) -> bool:
        # A run's set-up step repeats the previous run's last step: write it once, as LAMMPS.
        return step % self.every == 0 and step != self.last_step

    def _open(self, mode):
        if self._fp is None:
            try:
                self._fp = open(self.path, mode)
            except OSError as exc:
                raise MdgpuError(f"cannot open dump file {self.path}: {exc.strerror}") from None
        return self._fp

    def _order(self, state):
        idx = np.flatnonzero(state.in_group(self.bit)) if self.bit != 1 else np.arange(state.natoms)
        if self.sort_id:
            idx = idx[np.argsort(state.ids[idx], kind="stable")]
        return idx

    def close(self):
        if self._fp is not None:
            self._fp.close()
            self._fp = None


def _field(state, name, order):
    box = state.box
    L = box.lengths
    if name == "id":
        return state.ids[order]
    if name == "type":
        return state.types[order]
    if name == "mass":
        return state.per_atom_mass()[order]
    axis = "xyz".index(name[1]) if name[0] in "vfi" else "xyz".index(name[0])
    if name in ("x", "y", "z"):
        return state.x[order, axis]
    if name in ("xs", "ys", "zs"):
        return (state.x[order, axis] - box.lo[axis]) / L[axis]
    if name in ("xu", "yu", "zu"):
        return state.x[order, axis] + state.image[order, axis] * L[axis]
    if name in ("ix", "iy", "iz"):
        return state.image[order, axis]
    if name[0] == "v":
        return state.v[order, axis]
    return state.f[order, axis]


class TextDump(Dump):
    """``dump atom`` (id type xs ys zs) and ``dump custom`` with a field list."""

    def __init__(self, dump_id, every, path, fields, style, protect=()):
        super().__init__(dump_id, every, path, protect)
        for f in fields:
            if f not in CUSTOM_FIELDS:
                raise MdgpuError(f"dump custom field {f} is not supported by mdgpu")
        self.fields = list(fields)
        self.style = style
        self.formats = {}

    def set_format(self, kind, fmt):
        """dump_modify format line|int|float: C-style formats, checked on a sample value."""
        try:
            if kind == "line":
                parts = fmt.split()
                if len(parts) != len(self.fields):
                    raise MdgpuError(f"format line needs {len(self.fields)} formats, got {len(parts)}")
                for p, f in zip(parts, self.fields):
                    p % (1 if f in INT_FIELDS else 1.5)
            else:
                fmt % (1 if kind == "int" else 1.5)
        except (TypeError, ValueError):
            raise MdgpuError(f"invalid dump format {fmt!r}") from None
        self.formats[kind] = fmt

    def write(self, state, step):
        self.last_step = step
        fp = self._open("w")
        order = self._order(state)
        box = state.box
        bounds = box.boundary_string
        head = [f"ITEM: TIMESTEP\n{step}\n", f"ITEM: NUMBER OF ATOMS\n{len(order)}\n",
                f"ITEM: BOX BOUNDS {bounds}\n"]
        for d in range(3):
            head.append(f"{box.lo[d]:-1.16e} {box.hi[d]:-1.16e}\n")
        head.append("ITEM: ATOMS " + " ".join(self.fields) + "\n")
        fp.write("".join(head))
        cols = [_field(state, f, order) for f in self.fields]
        if "line" in self.formats:
            fmts = self.formats["line"].split()
        else:
            fmts = [self.formats.get("int", "%d") if f in INT_FIELDS else self.formats.get("float", "%g")
                    for f in self.fields]
        if len(order):
            table = np.empty((len(order), len(cols)), dtype=object)
            for c, col in enumerate(cols):
                table[:, c] = col
            np.savetxt(fp, table, fmt=" ".join(fmts))
        fp.flush()


class DCDDump(Dump):
    """CHARMM/NAMD DCD: float32 wrapped coordinates, unit cell per frame, atoms in id order."""

    style = "dcd"

    def __init__(self, dump_id, every, path, dt, protect=()):
        super().__init__(dump_id, every, path, protect)
        self.sort_id = True
        self.dt = dt
        self.nframes = 0

    def _header(self, fp, natoms, step):
        icntrl = [0] * 20
        icntrl[0] = 0          # number of frames, updated after every frame
        icntrl[1] = step       # first step
        icntrl[2] = self.every  # steps between frames
        icntrl[3] = step       # last step, updated after every frame
        icntrl[10] = 1         # frames carry a unit cell
        icntrl[19] = 24        # CHARMM version the layout follows
        block = b"CORD" + struct.pack("<9i", *icntrl[:9]) + struct.pack("<f", self.dt) + \
            struct.pack("<10i", *icntrl[10:])
        fp.write(struct.pack("<i", 84) + block + struct.pack("<i", 84))
        title1 = b"Created by mdgpu".ljust(80)
        title2 = ("Created " + time.strftime("%Y-%m-%d %H:%M:%S")).encode().ljust(80)
        fp.write(struct.pack("<ii", 164, 2) + title1 + title2 + struct.pack("<i", 164))
        fp.write(struct.pack("<iii", 4, natoms, 4))

    def write(self, state, step):
        self.last_step = step
        fp = self._open("wb")
        order = self._order(state)
        n = len(order)
        if self.nframes == 0:
            self._header(fp, n, step)
        L = state.box.lengths
        # Unit cell as (A, cos gamma, B, cos beta, cos alpha, C), the form readers accept.
        cell = struct.pack("<6d", L[0], 0.0, L[1], 0.0, 0.0, L[2])
        fp.write(struct.pack("<i", 48) + cell + struct.pack("<i", 48))
        for d in range(3):
            fp.write(struct.pack("<i", 4 * n))
            fp.write(np.ascontiguousarray(state.x[order, d], dtype="<f4").tobytes())
            fp.write(struct.pack("<i", 4 * n))
        self.nframes += 1
        end = fp.tell()
        fp.seek(8)
        fp.write(struct.pack("<i", self.nframes))
        fp.seek(20)
        fp.write(struct.pack("<i", step))
        fp.seek(end)
        fp.flush()
