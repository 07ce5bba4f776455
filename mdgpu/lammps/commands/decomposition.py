"""LAMMPS's parallel-decomposition commands on one process: ``processors``, ``comm_style``,
``comm_modify``, ``balance``. They are checked as LAMMPS checks them and change nothing in a
one-process run; ``balance`` prints the statistics a one-process LAMMPS prints (its load is
the sum of the atoms' weights, its imbalance factor 1)."""
from __future__ import annotations

import time

from ...errors import MdgpuError, NotSupportedError
from ...fix._balance_weights import BalanceWeights, _g, check_shift, imbalance
from ...parse import integer, logical, number

MAPS = ("cart", "cart/reorder", "xyz", "xzy", "yxz", "yzx", "zxy", "zyx")


class DecompositionCommands:
    def cmd_processors(self, args):
        if self.sim.state is not None:
            raise MdgpuError("Processors command after simulation box is defined")
        if len(args) < 3:
            raise MdgpuError("Illegal processors command")
        for w in args[:3]:
            if w == "*":
                continue
            p = integer(w)
            if p < 0:
                raise MdgpuError("Illegal processors command")
            if p > 1:  # LAMMPS refuses it when the box is made; mdgpu is one process
                raise MdgpuError("Specified processors != physical processors")
        k = 3
        while k < len(args):
            key = args[k]
            if k + 1 >= len(args):
                raise MdgpuError("Illegal processors command")
            val = args[k + 1]
            if key == "grid":
                if val != "onelevel":
                    raise NotSupportedError(f"processors grid {val} is not supported by mdgpu")
                k += 2
            elif key == "map":
                if val not in MAPS:
                    raise MdgpuError("Illegal processors command")
                k += 2
            elif key == "part":
                raise MdgpuError("Cannot use processors part command without using partitions")
            elif key == "file":
                raise NotSupportedError("processors file is not supported by mdgpu")
            else:
                raise MdgpuError("Illegal processors command")

    def cmd_comm_style(self, args):
        if len(args) < 1:
            raise MdgpuError("Illegal comm_style command: missing argument(s)")
        if args[0] not in ("brick", "tiled"):
            raise MdgpuError(f"Unknown comm_style argument: {args[0]}")
        self.sim.comm_style = args[0]

    def cmd_comm_modify(self, args):
        if not args:
            raise MdgpuError("Illegal comm_modify command: missing argument(s)")
        mode = getattr(self.sim, "comm_mode", "single")
        k = 0
        while k < len(args):
            key = args[k]
            if key not in ("mode", "cutoff", "cutoff/multi", "reduce/multi", "group", "vel"):
                raise MdgpuError(f"Unknown comm_modify keyword: {key}")
            if key != "reduce/multi" and k + 1 >= len(args):
                raise MdgpuError(f"Illegal comm_modify {key} command: missing argument(s)")
            if key == "mode":
                if args[k + 1] not in ("single", "multi", "multi/old"):
                    raise MdgpuError(f"Unknown comm_modify mode argument: {args[k + 1]}")
                if args[k + 1] != "single":
                    raise MdgpuError(f"Cannot use comm mode '{args[k + 1]}' without 'multi' style neighbor lists")
                mode = args[k + 1]
            elif key == "cutoff":
                cut = number(args[k + 1])
                if cut < 0.0:
                    raise MdgpuError(f"Invalid cutoff {_g(cut)} in comm_modify command")
            elif key in ("cutoff/multi", "reduce/multi"):
                if mode == "single":
                    raise MdgpuError("Use cutoff keyword to set cutoff in single mode")
            elif key == "group":
                if not self.sim.groups.exists(args[k + 1]):
                    raise MdgpuError(f"Invalid comm_modify keyword: group {args[k + 1]} not found")
            else:
                logical(args[k + 1])  # ghost velocities: nothing to communicate on one process
            k += 1 if key == "reduce/multi" else 2
        self.sim.comm_mode = mode

    def cmd_balance(self, args):
        st = self.sim.state
        if st is None:
            raise MdgpuError("Balance command before simulation box is defined")
        self.out.print("Balancing ...")
        if len(args) < 2:
            raise MdgpuError("Illegal balance command: missing argument(s)")
        thresh = number(args[0])
        style, bstr, k = None, "", 1
        flags = {}
        while k < len(args):
            w = args[k]
            if w in ("x", "y", "z"):
                if style not in (None, "xyz"):
                    raise MdgpuError("Illegal balance command")
                style = "xyz"
                if k + 1 < len(args) and args[k + 1] == "uniform":
                    flags[w] = "uniform"
                    k += 2
                else:  # one process: no cut between 0 and 1 to give
                    flags[w] = "user"
                    k += 1
            elif w == "shift":
                if style is not None:
                    raise MdgpuError("Illegal balance command")
                if k + 4 > len(args):
                    raise MdgpuError("Illegal balance shift command: missing argument(s)")
                style, bstr = "shift", args[k + 1]
                niter = integer(args[k + 2])
                if niter <= 0:
                    raise MdgpuError(f"Illegal balance shift value {niter}")
                if number(args[k + 3]) < 1.0:
                    raise MdgpuError(f"Illegal balance stop threshold value {args[k + 3]}")
                k += 4
            elif w == "rcb":
                if style is not None:
                    raise MdgpuError("Illegal balance command")
                style = "rcb"
                k += 1
            else:
                break
        if style == "xyz" and "z" in flags and st.box.dimension == 2:
            raise MdgpuError("Cannot balance in z dimension for 2d simulation")
        if style == "shift":
            check_shift(bstr, st.box.dimension, "Balance")
        comm = getattr(self.sim, "comm_style", "brick")
        if style == "rcb" and comm == "brick":
            raise MdgpuError("Balance rcb cannot be used with comm_style brick")
        weights = BalanceWeights.parse(args[k:], self.sim, self.vars)
        t0 = time.perf_counter()
        weights.init(False)
        imbinit, maxinit = imbalance(weights.compute(self.sim, self.vars))
        layout = getattr(self.sim, "comm_layout", "uniform")
        if not (layout == "tiled" and style != "rcb") and imbinit < thresh:
            return
        niter = 0
        if style == "xyz":
            uniform = all(flags.get(d) == "uniform" for d in "xyz")
            if layout == "uniform" and "user" in flags.values():
                layout = "nonuniform"
            elif layout in ("nonuniform", "tiled"):
                layout = "uniform" if uniform else "nonuniform"
        elif style == "shift":
            layout = "nonuniform"
            # one pass balances a dimension on one process, and the stop threshold (>= 1)
            # is met after the first dimension
            niter = 1 if st.natoms else 0
        elif style == "rcb":
            layout = "tiled"
        self.sim.comm_layout = layout
        imbfinal, maxfinal = imbinit, maxinit  # the same weights, on the same one process
        lines = [f" rebalancing time: {time.perf_counter() - t0:.3f} seconds", f"  iteration count = {niter}"]
        lines += weights.info()
        lines += [f"  initial/final maximal load/proc = {maxinit:.8g} {maxfinal:.8g}",
                  f"  initial/final imbalance factor  = {imbinit:.8g} {imbfinal:.8g}"]
        if style != "rcb":
            lines += ["  x cuts: 0 1", "  y cuts: 0 1", "  z cuts: 0 1"]
        self.out.print("\n".join(lines))
