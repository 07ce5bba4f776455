"""``read_data`` and ``write_data`` (atomic style)."""
from __future__ import annotations

import os

import numpy as np

from ...domain import reset_box
from ...errors import MdgpuError, NotSupportedError, OutputError
from ...state import State
from ...textout import is_input
from ..data_file import read_data_file, write_data_file
from .common import _check_args
from .geometry import box_words


class DataCommands:
    def cmd_read_data(self, args):
        _check_args(args, 1, "read_data FILE")
        if self.sim.state is not None:
            raise NotSupportedError("read_data into an existing box (add/offset/shift) is not supported by mdgpu")
        if len(args) > 1:
            raise NotSupportedError(f"read_data keyword {args[1]} is not supported by mdgpu")
        d = read_data_file(args[0])
        if os.path.abspath(args[0]) not in self.protect:
            self.protect.append(os.path.abspath(args[0]))
        st = State(box=self._new_box(d.lo, d.hi, "Read_data", tilt=d.tilt), ntypes=d.ntypes)
        order = np.argsort(d.ids, kind="stable")
        st.x = d.x[order].copy()
        st.v = d.v[order].copy()
        st.f = np.zeros_like(st.x)
        st.types = d.types[order].astype(np.int32)
        st.ids = d.ids[order].copy()
        st.image = d.image[order].astype(np.int32)
        st.mask = np.ones(len(st.ids), dtype=np.int32)
        for t, m in d.masses.items():
            if m <= 0.0:
                raise MdgpuError(f"{args[0]}: mass of type {t} must be positive")
            st.mass[t] = m
            st.mass_set[t] = True
        if st.box.dimension == 2 and np.any(st.x[:, 2] != 0.0):
            raise MdgpuError("Read_data atom z coord is non-zero for 2d simulation")
        st.wrap()  # atoms outside a periodic box are mapped in, their image flags adjusted
        reset_box(st.box, st.x)  # LAMMPS shrink-wraps a read box at once
        self.sim.state = st
        self.out.print(f"Reading data file ...\n  {box_words(st.box)}")
        self._print_skew_warning()
        self.out.print(f"  reading atoms ...\n  {st.natoms} atoms")
        self._box_created()
        if d.pair_coeffs:
            if self.sim.pair is None:
                raise MdgpuError("the data file has pair coefficients: set pair_style before read_data")
            for i, j, vals in d.pair_coeffs:
                self.sim.pair.data_coeff(i, j, vals, args[0])

    def cmd_write_data(self, args):
        _check_args(args, 1, "write_data FILE [nocoeff]")
        st = self._need_box()
        coeff = True
        for word in args[1:]:
            if word == "nocoeff":
                coeff = False
            elif word in ("nofix", "nolabelmap"):
                pass  # nothing of mdgpu's fixes is stored in data files
            elif word == "pair":
                raise NotSupportedError("write_data pair ii|ij is not supported by mdgpu (it picks the form)")
            else:
                raise MdgpuError(f"unknown write_data keyword {word}")
        path = args[0]
        if is_input(path, self.protect):
            raise OutputError(f"data file {path} is an input file; refusing to overwrite it")
        self.sim.backend.sync_to_host(st)
        write_data_file(path, st, self.sim.step, self.sim.pair if coeff else None, self.sim.units.name)
