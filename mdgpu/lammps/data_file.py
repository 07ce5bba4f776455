"""LAMMPS data files, atomic style: read (header, Masses, Pair Coeffs, Atoms, Velocities)
and write. Numbers are written in shortest round-trip form, so a file read back gives the
same doubles."""
from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass, field

import numpy as np

from ..errors import MdgpuError, OutputError, os_reason, read_text
from ..signals import critical
from .. import parse

HEADER_COUNTS = ("atoms", "atom types", "bonds", "angles", "dihedrals", "impropers", "bond types",
                 "angle types", "dihedral types", "improper types", "extra bond per atom",
                 "extra angle per atom", "extra dihedral per atom", "extra improper per atom",
                 "extra special per atom", "ellipsoids", "lines", "triangles", "bodies")
SECTIONS = ("Atoms", "Velocities", "Masses", "Pair Coeffs", "PairIJ Coeffs", "Bonds", "Angles",
            "Dihedrals", "Impropers", "Bond Coeffs", "Angle Coeffs", "Dihedral Coeffs",
            "Improper Coeffs", "BondBond Coeffs", "Ellipsoids", "Lines", "Triangles", "Bodies")


@dataclass
class DataFile:
    natoms: int = 0
    ntypes: int = 0
    lo: np.ndarray = field(default_factory=lambda: np.zeros(3))
    hi: np.ndarray = field(default_factory=lambda: np.zeros(3))
    tilt: tuple = None  # (xy, xz, yz) when the header has the tilt line
    masses: dict = field(default_factory=dict)
    pair_coeffs: list = field(default_factory=list)  # (i, j, [values])
    ids: np.ndarray = None
    types: np.ndarray = None
    x: np.ndarray = None
    image: np.ndarray = None
    v: np.ndarray = None


def _strip(line):
    return line.split("#", 1)[0].strip()


def read_data_file(path: str) -> DataFile:
    lines = read_text(path, "data file").splitlines()
    d = DataFile()
    k = 1  # the first line is a title
    seen_box = [False, False, False]
    # Header: until the first section keyword.
    while k < len(lines):
        text = _strip(lines[k])
        if not text:
            k += 1
            continue
        if text in SECTIONS:
            break
        words = text.split()
        rest = " ".join(words[1:])
        if rest in HEADER_COUNTS:
            if not parse._INTEGER.match(words[0]) or words[0].startswith("-"):
                # LAMMPS's header patterns take digits only: a negative count is no header line
                raise MdgpuError(f"{path}:{k + 1}: Unknown identifier in data file: {text}")
            n = _big(words[0], path, k)
            if rest == "atoms" and n > parse.INT_MAX:
                raise MdgpuError(f"{path}:{k + 1}: {n} atoms: more than 32-bit atom ids allow "
                                 f"({parse.INT_MAX}, LAMMPS's default tagint)")
            if rest == "atom types":
                n = _int(words[0], path, k, rest)
            if rest == "atoms":
                d.natoms = n
            elif rest == "atom types":
                d.ntypes = n
            elif n != 0:
                raise MdgpuError(f"{path}:{k + 1}: '{rest}' is not supported by mdgpu (atomic style only)")
        elif len(words) == 4 and words[2:] in (["xlo", "xhi"], ["ylo", "yhi"], ["zlo", "zhi"]):
            dim = "xyz".index(words[2][0])
            d.lo[dim] = _float(words[0], path, k)
            d.hi[dim] = _float(words[1], path, k)
            if d.hi[dim] <= d.lo[dim]:
                raise MdgpuError(f"{path}:{k + 1}: box bounds must have lo < hi")
            seen_box[dim] = True
        elif len(words) == 6 and words[3:] == ["xy", "xz", "yz"]:
            d.tilt = tuple(_float(w, path, k) for w in words[:3])  # a triclinic box, zero tilts too
        else:
            raise MdgpuError(f"{path}:{k + 1}: unknown header line {text!r}")
        k += 1
    if d.ntypes < 1:
        raise MdgpuError(f"{path}: the header must give at least 1 atom type")
    if not all(seen_box):
        for dim in range(3):
            if not seen_box[dim]:
                d.lo[dim], d.hi[dim] = -0.5, 0.5  # LAMMPS's default box
    have_atoms = False
    while k < len(lines):
        text = _strip(lines[k])
        if not text:
            k += 1
            continue
        name = text
        style_hint = lines[k].split("#", 1)[1].strip() if "#" in lines[k] else ""
        if name not in SECTIONS:
            raise MdgpuError(f"{path}:{k + 1}: unknown section {name!r}")
        if name in ("Masses", "Pair Coeffs"):
            count = d.ntypes
        elif name == "PairIJ Coeffs":
            count = d.ntypes * (d.ntypes + 1) // 2
        elif name in ("Atoms", "Velocities"):
            count = d.natoms
        else:
            raise MdgpuError(f"{path}:{k + 1}: section {name} is not supported by mdgpu (atomic style only)")
        if name == "Atoms" and style_hint and style_hint != "atomic":
            raise MdgpuError(f"{path}:{k + 1}: atom style {style_hint} is not supported by mdgpu (only atomic)")
        k += 1
        rows = []
        while len(rows) < count:
            if k >= len(lines):
                raise MdgpuError(f"{path}: section {name} ends after {len(rows)} of {count} lines")
            text = _strip(lines[k])
            if text:
                rows.append((k, text.split()))
            k += 1
        if name == "Masses":
            for ln, w in rows:
                if len(w) != 2:
                    raise MdgpuError(f"{path}:{ln + 1}: Invalid format in Masses section of data file: {' '.join(w)}")
                t = _int(w[0], path, ln, "type")
                _check_type(t, d.ntypes, path, ln)
                d.masses[t] = _float(w[1], path, ln)
        elif name in ("Pair Coeffs", "PairIJ Coeffs"):
            for ln, w in rows:
                if name == "Pair Coeffs":
                    t = _int(w[0], path, ln, "type")
                    _check_type(t, d.ntypes, path, ln)
                    d.pair_coeffs.append((t, t, [_float(x, path, ln) for x in w[1:]]))
                else:
                    i, j = _int(w[0], path, ln, "type"), _int(w[1], path, ln, "type")
                    _check_type(i, d.ntypes, path, ln)
                    _check_type(j, d.ntypes, path, ln)
                    d.pair_coeffs.append((min(i, j), max(i, j), [_float(x, path, ln) for x in w[2:]]))
        elif name == "Atoms":
            have_atoms = True
            ids = np.empty(count, dtype=np.int64)
            types = np.empty(count, dtype=np.int32)
            x = np.empty((count, 3))
            image = np.zeros((count, 3), dtype=np.int32)
            ncol = len(rows[0][1]) if rows else 5
            for n, (ln, w) in enumerate(rows):
                # LAMMPS: every line has the first line's count, 5 or 8 (id type x y z [ix iy iz])
                if len(w) != ncol or ncol not in (5, 8):
                    raise MdgpuError(f"{path}:{ln + 1}: Incorrect format in Atoms section of data file: "
                                     f"{' '.join(w)}")
                ids[n] = _int(w[0], path, ln, "atom id")
                if ids[n] <= 0:
                    raise MdgpuError(f"{path}:{ln + 1}: Invalid atom ID {ids[n]} in line {n + 1} of Atoms "
                                     "section of data file")
                types[n] = _int(w[1], path, ln, "type")
                _check_type(int(types[n]), d.ntypes, path, ln)
                x[n] = [_float(c, path, ln) for c in w[2:5]]
                if len(w) == 8:
                    image[n] = [_int(c, path, ln, "image flag") for c in w[5:8]]
            if len(np.unique(ids)) != count:
                raise MdgpuError(f"{path}: Duplicate atom IDs exist")
            d.ids, d.types, d.x, d.image = ids, types, x, image
        else:  # Velocities
            if not have_atoms:
                raise MdgpuError(f"{path}: the Velocities section must follow the Atoms section")
            where = {int(a): n for n, a in enumerate(d.ids)}
            v = np.zeros((count, 3))
            for ln, w in rows:
                if len(w) != 4:
                    raise MdgpuError(f"{path}:{ln + 1}: Incorrect format in Velocities section of data file: "
                                     f"{' '.join(w)}")
                a = _int(w[0], path, ln, "atom id")
                if a not in where:
                    raise MdgpuError(f"{path}:{ln + 1}: velocity for unknown atom id {a}")
                v[where[a]] = [_float(c, path, ln) for c in w[1:4]]
            d.v = v
    if d.natoms and not have_atoms:
        raise MdgpuError(f"{path}: the header announces {d.natoms} atoms but there is no Atoms section")
    if d.ids is None:
        d.ids, d.types = np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int32)
        d.x, d.image = np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int32)
    if d.v is None:
        d.v = np.zeros((len(d.ids), 3))
    return d


def _int(word, path, ln, what):
    """A 32-bit integer of line ``ln`` (0-based), with LAMMPS's message and the place."""
    try:
        return parse.integer(word)
    except MdgpuError as exc:
        raise MdgpuError(f"{path}:{ln + 1}: {exc}") from None


def _big(word, path, ln):
    try:
        return parse.bigint(word)
    except MdgpuError as exc:
        raise MdgpuError(f"{path}:{ln + 1}: {exc}") from None


def _float(word, path, ln):
    try:
        return parse.number(word)
    except MdgpuError as exc:
        raise MdgpuError(f"{path}:{ln + 1}: {exc}") from None


def _check_type(t, ntypes, path, ln):
    if not 1 <= t <= ntypes:
        raise MdgpuError(f"{path}:{ln + 1}: atom type {t} is out of range 1-{ntypes}")


def _num(v) -> str:
    return repr(float(v))


def write_data_file(path, state, step, pair=None, units="lj"):
    """Write ``state`` as an atomic-style data file (atoms in id order); ``units``: the unit
    style named in the header, as LAMMPS's."""
    box = state.box
    out = [f"LAMMPS data file via mdgpu write_data, timestep = {step}, units = {units}", "",
           f"{state.natoms} atoms", f"{state.ntypes} atom types", ""]
    for d, name in enumerate(("x", "y", "z")):
        out.append(f"{_num(box.lo[d])} {_num(box.hi[d])} {name}lo {name}hi")
    if box.triclinic:
        out.append(f"{_num(box.xy)} {_num(box.xz)} {_num(box.yz)} xy xz yz")
    out += ["", "Masses", ""]
    for t in range(1, state.ntypes + 1):
        if state.mass_set[t]:
            out.append(f"{t} {_num(state.mass[t])}")
    if pair is not None and all(pair.setflag[t, t] for t in range(1, state.ntypes + 1)):
        title, rows = pair.data_lines()
        out += ["", title, ""]
        out += [" ".join([str(k) for k in key] + [_num(v) for v in vals]) for key, vals in rows]
    order = np.argsort(state.ids, kind="stable")
    # Atoms drift out of the box between neighbour builds; the file holds them wrapped, as
    # LAMMPS's write_data does, without disturbing the running state.
    xs, ims = state.wrapped()
    out += ["", "Atoms # atomic", ""]
    for i in order:
        x, im = xs[i], ims[i]
        out.append(f"{state.ids[i]} {state.types[i]} {_num(x[0])} {_num(x[1])} {_num(x[2])} {im[0]} {im[1]} {im[2]}")
    out += ["", "Velocities", ""]
    for i in order:
        v = state.v[i]
        out.append(f"{state.ids[i]} {_num(v[0])} {_num(v[1])} {_num(v[2])}")
    write_atomically(path, "\n".join(out) + "\n", "data file")


def write_atomically(path, text, what):
    """Write ``text`` to ``path`` through a temporary file in the same folder, renamed over
    the old file only once complete: a full disk or a signal leaves the old file as it was."""
    target = os.path.realpath(path)  # a symbolic link keeps pointing at the new file
    folder = os.path.dirname(target) or "."
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix="." + os.path.basename(target) + ".", suffix=".tmp")
    except OSError as exc:
        raise OutputError(f"cannot write {what} {path}: {os_reason(exc)}") from None
    try:
        with critical(), os.fdopen(fd, "w") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
            try:
                mode = os.stat(target).st_mode & 0o7777
            except OSError:
                umask = os.umask(0)
                os.umask(umask)
                mode = 0o666 & ~umask
            os.chmod(tmp, mode)
            os.replace(tmp, target)
    except OSError as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise OutputError(f"cannot write {what} {path}: {os_reason(exc)}") from None
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
