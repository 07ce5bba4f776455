"""``dump ID group h5md N FILE.h5 ELEMENTS...``: H5MD files (de Buyl, Colberg and Hoefling, H5MD:
a structured, efficient, and portable file format for molecular data, CPC 185, 1546 (2014))
with LAMMPS's dump h5md keywords and layout.

Elements ``position`` (with ``image``), ``velocity``, ``force``, ``species``, each with an
optional ``every N_element`` sub-interval (written on steps that are multiples of
N * N_element); ``box yes|no`` (the edges go with the positions, or every N steps without
them), ``author NAME``, ``create_group yes``. Each element is an H5MD time-dependent group
/particles/GROUP/NAME/{step,time,value}; values in double precision (ints for image and
species), atoms in id order, positions wrapped unless ``dump_modify unwrap yes``. Written
with h5py (the ``analysis`` extra); every frame is flushed, and a run after ``close()``
appends to the same datasets.
"""
from __future__ import annotations

import numpy as np

from .. import parse
from ..errors import MdgpuError, NotSupportedError, OutputError, optional_import, os_reason
from ..signals import critical
from ..textout import is_input
from .dump import Dump

ELEMENTS = ("position", "velocity", "force", "species")


def _version():
    """mdgpu's installed version (not imported from the package: the front end is below it)."""
    from importlib.metadata import PackageNotFoundError, version
    try:
        return version("mdgpu")
    except PackageNotFoundError:
        return "unknown"


class H5MDDump(Dump):
    style = "h5md"

    def __init__(self, dump_id, every, path, args, group_name, sim, protect=()):
        super().__init__(dump_id, every, path, protect)
        self._h5py = optional_import("h5py", "analysis", "dump h5md")
        if sim.state.box.triclinic:
            raise MdgpuError("Invalid domain for dump h5md: only orthogonal boxes are supported")
        self.sim = sim
        self.sort_id = True
        self.unwrap = False
        self.group_name = group_name
        self.author = None
        self.do_box = True
        self.every_of = {}  # element -> sub-interval
        self.image = False
        k = 0
        while k < len(args):
            word = args[k]
            if word in ELEMENTS:
                n = 1
                if k + 1 < len(args) and args[k + 1] == "every":
                    if k + 2 >= len(args):
                        raise MdgpuError("Illegal dump h5md command")
                    n = parse.integer(args[k + 2], f"dump h5md {word} every")
                    if n <= 0:
                        raise MdgpuError("Illegal dump h5md command")
                    k += 2
                self.every_of[word] = n
                k += 1
            elif word == "image":
                if "position" not in self.every_of:
                    raise MdgpuError("Illegal dump h5md command: image must follow position")
                self.image = True
                k += 1
            elif word in ("box", "create_group", "author"):
                if k + 1 >= len(args):
                    raise MdgpuError("Invalid number of arguments in dump h5md")
                if word == "box":
                    self.do_box = parse.yesno(args[k + 1], "dump h5md box")
                elif word == "create_group":
                    parse.yesno(args[k + 1], "dump h5md create_group")  # one group per file here
                else:
                    if self.author is not None:
                        raise MdgpuError("Illegal dump h5md command: author argument repeated")
                    self.author = args[k + 1]
                k += 2
            elif word == "file_from":
                raise NotSupportedError("dump h5md file_from is not supported by mdgpu")
            elif word == "charge":
                raise MdgpuError("Requesting non-allocated quantity q in dump_h5md")
            else:
                raise MdgpuError(f"Invalid argument to dump h5md: {word}")
        if not self.every_of:
            raise MdgpuError("Illegal dump h5md command")
        self._file = None

    def modify(self, key, values):
        """dump_modify keywords of dump h5md; returns how many values it used (0: not ours)."""
        if key == "unwrap":
            self.unwrap = parse.yesno(values[0], "dump_modify unwrap")
            return 1
        if key == "sort" and values[0] != "id":
            raise MdgpuError("Dump h5md requires sorting by atom ID")
        return 0

    # --- the file ----------------------------------------------------------------------
    def _open_file(self, natoms, dim, periodic):
        if self._file is not None:
            return self._file
        if is_input(self.path, self.protect):
            raise OutputError(f"dump file {self.path} is an input file; refusing to overwrite it")
        h5py = self._h5py
        try:
            f = h5py.File(self.path, "a" if self._opened else "w")
        except OSError as exc:
            raise OutputError(f"cannot open dump file {self.path}: {os_reason(exc)}") from None
        if not self._opened:
            h = f.create_group("h5md")
            h.attrs["version"] = np.array([1, 0], dtype=np.int32)
            h.create_group("author").attrs["name"] = self.author if self.author is not None else "N/A"
            c = h.create_group("creator")
            c.attrs["name"], c.attrs["version"] = "mdgpu", _version()
            g = f.create_group(f"particles/{self.group_name}")
            for name in self.every_of:
                shape = (natoms,) if name == "species" else (natoms, dim)
                self._element(g, name, shape, np.int32 if name == "species" else np.float64)
            if "position" in self.every_of and self.image:
                self._element(g, "image", (natoms, dim), np.int32)
            if self.do_box or "position" in self.every_of:
                box = g.create_group("box")
                box.attrs["dimension"] = np.int32(dim)
                box.attrs["boundary"] = np.array(["periodic" if p else "none" for p in periodic[:dim]],
                                                 dtype=h5py.string_dtype())
                self._element(box, "edges", (dim,), np.float64)
        self._file = f
        self._opened = True
        return f

    @staticmethod
    def _element(group, name, shape, dtype):
        e = group.create_group(name)
        e.create_dataset("step", shape=(0,), maxshape=(None,), dtype=np.int64, chunks=True)
        e.create_dataset("time", shape=(0,), maxshape=(None,), dtype=np.float64, chunks=True)
        e.create_dataset("value", shape=(0, *shape), maxshape=(None, *shape), dtype=dtype,
                         chunks=(1, *shape))

    @staticmethod
    def _append(e, step, time, value):
        n = e["step"].shape[0]
        for name in ("step", "time", "value"):
            e[name].resize(n + 1, axis=0)
        e["step"][n], e["time"][n], e["value"][n] = step, time, value

    def write(self, state, step):
        self.last_step = step
        box = state.box
        dim = box.dimension
        order = self._order(state)
        time = step * self.sim.dt
        values = {}
        due = {name: step % (n * self.every) == 0 for name, n in self.every_of.items()}
        if due.get("position"):
            x = state.x[order]
            if self.unwrap:
                x = x + state.image[order] * np.asarray(box.lengths, dtype=np.float64)
            values["position"] = x[:, :dim]
            if self.image:
                values["image"] = state.image[order, :dim].astype(np.int32)
        if due.get("velocity"):
            values["velocity"] = state.v[order, :dim]
        if due.get("force"):
            values["force"] = state.f[order, :dim]
        if due.get("species"):
            values["species"] = state.types[order].astype(np.int32)
        edges = np.asarray(box.lengths, dtype=np.float64)[:dim]
        box_due = due.get("position") if "position" in self.every_of else self.do_box
        with critical():
            try:
                f = self._open_file(len(order), dim, box.periodic)
                g = f[f"particles/{self.group_name}"]
                for name, value in values.items():
                    self._append(g[name], step, time, value)
                if box_due:
                    self._append(g["box/edges"], step, time, edges)
                f.flush()
            except OSError as exc:
                raise OutputError(f"cannot write dump file {self.path}: {os_reason(exc)}") from None

    def close(self):
        f, self._file = self._file, None
        if f is not None:
            try:
                f.close()
            except OSError as exc:
                raise OutputError(f"cannot write dump file {self.path}: {os_reason(exc)}") from None
