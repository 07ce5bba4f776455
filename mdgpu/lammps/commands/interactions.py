"""Pair style, coefficients, mixing, neighbour settings."""
from __future__ import annotations

from ... import styles
from .. import known_names
from ...errors import MdgpuError, NotSupportedError
from ...parse import nargs
from .common import _check_args, _finite, _int, _yesno


class InteractionCommands:
    def cmd_pair_style(self, args):
        _check_args(args, 1, "pair_style STYLE ARGS")
        cls = styles.lookup("pair", args[0])
        if cls is None:
            if not known_names.kind_of("pair", args[0]):
                raise MdgpuError(f"unknown pair style {args[0]}")
            raise NotSupportedError(f"pair_style {args[0]} is not supported by mdgpu "
                                    f"(supported: {', '.join(sorted(styles.load('pair')))})")
        old = self.sim.pair
        if old is not None and type(old) is cls:
            # Same style again: coefficients and pair_modify settings stay, every set pair
            # takes the new global cutoff (LAMMPS's rule).
            old.settings(args[1:])
            return
        pair = cls()
        pair.exclude = self.sim.neighbor.exclude
        pair.settings(args[1:])
        if self.sim.state is not None:
            pair.allocate(self.sim.state.ntypes)
        # Before the box (e.g. ahead of read_data) the style waits for the type count; it
        # takes pair_modify settings meanwhile, as LAMMPS does.
        self.sim.pair = pair

    def _pair(self):
        if self.sim.pair is None:
            raise MdgpuError("pair_style must be set before this command")
        return self.sim.pair

    def cmd_pair_coeff(self, args):
        self._need_box()
        pair = self._pair()
        _check_args(args, 2, pair.coeff_usage())
        pair.coeff(args)

    def cmd_pair_modify(self, args):
        _check_args(args, 2, "pair_modify shift|mix|tail VALUE")
        pair = self._pair()
        k = 0
        while k < len(args):
            key = args[k]
            if key in ("pair", "special", "table", "table/disp", "tabinner", "tabinner/disp",
                       "compute", "nofdotr", "neigh/trim"):
                raise NotSupportedError(f"pair_modify keyword {key} is not supported by mdgpu")
            if k + 1 >= len(args):
                raise MdgpuError(f"missing value for pair_modify keyword {key}")
            pair.modify(key, args[k + 1])
            k += 2

    def cmd_neighbor(self, args):
        nargs(args, 2, "neighbor")
        skin = _finite(args[0], "skin")
        if skin < 0.0:
            raise MdgpuError(f"skin must not be negative, got {args[0]}")
        if args[1] not in ("bin", "nsq"):
            raise NotSupportedError(f"neighbor style {args[1]} is not supported by mdgpu (bin or nsq)")
        self.sim.neighbor.skin = skin

    def cmd_neigh_modify(self, args):
        if args != ["exclude"]:  # (LAMMPS's own message for a bare exclude)
            _check_args(args, 2, "neigh_modify every N delay N check yes|no")
        nb = self.sim.neighbor
        k = 0
        while k < len(args):
            key = args[k]
            if key == "exclude":
                k = self._neigh_exclude(args, k + 1)
                continue
            if k + 1 >= len(args):
                raise MdgpuError(f"missing value for neigh_modify keyword {key}")
            val = args[k + 1]
            if key == "every":
                nb.every = _int(val, "every")
                if nb.every <= 0:
                    raise MdgpuError(f"every must be a positive integer, got {val}")
            elif key == "delay":
                nb.delay = _int(val, "delay")
                if nb.delay < 0:
                    raise MdgpuError(f"delay must not be negative, got {val}")
            elif key == "check":
                nb.check = _yesno(val, key)
            elif key in ("page", "one", "binsize"):
                _finite(val, key)  # memory/binning hints: mdgpu sizes its lists itself
            elif key in ("once", "cluster", "include", "collection/type", "collection/interval"):
                raise NotSupportedError(f"neigh_modify keyword {key} is not supported by mdgpu")
            else:
                raise MdgpuError(f"unknown neigh_modify keyword {key}")
            k += 2

    def _neigh_exclude(self, args, k):
        """``exclude type M N`` | ``exclude none`` from args[k]; the index after it. Type
        pairs are kept by the neighbour settings and the pair style (its tables leave them
        out); LAMMPS checks the types when a run starts, so does the pair style."""
        if k >= len(args):
            raise MdgpuError("Illegal neigh_modify exclude command: missing argument(s)")
        nb, how = self.sim.neighbor, args[k]
        if how == "type":
            if k + 3 > len(args):
                raise MdgpuError("Illegal neigh_modify exclude type command: missing argument(s)")
            pair = (_int(args[k + 1], "type"), _int(args[k + 2], "type"))
            nb.exclude = (*nb.exclude, pair)
            k += 3
        elif how == "none":
            nb.exclude = ()
            k += 1
        elif how in ("molecule/intra", "molecule/inter"):
            raise MdgpuError("Neigh_modify exclude molecule requires atom attribute molecule")
        elif how == "group":
            raise NotSupportedError("neigh_modify exclude group is not supported by mdgpu")
        else:
            raise MdgpuError(f"Unknown neigh_modify exclude keyword: {how}")
        if self.sim.pair is not None:
            self.sim.pair.exclude = nb.exclude
        return k
