"""Per-atom weights of LAMMPS's ``balance`` / ``fix balance`` (``weight group|time|neigh|var|
store``) and what they amount to on one process: the load of the only process is the sum of
the weights and the imbalance factor is 1.

On one process LAMMPS's time and neigh weights with a factor other than 1 leave the weights
as they are (the lowest and highest per-process weight coincide); with factor 1 every weight
is scaled by the process's cost per atom (pair + neighbour seconds since the last balance;
neighbour pairs), as here.
"""
from __future__ import annotations

import numpy as np

from ..errors import MdgpuError, NotSupportedError
from ..parse import integer, logical, number


def _g(value):
    """fmt's ``{}`` of a double: the shortest form that reads back, without a trailing .0."""
    text = repr(float(value))
    return text[:-2] if text.endswith(".0") else text


class BalanceWeights:
    """The optional words of a balance command or fix (from ``weight`` on)."""

    def __init__(self, methods):
        self.methods = methods  # [(kind, params)] in the order given
        self.last_time = 0.0

    @property
    def uses_var(self):
        return any(kind == "var" for kind, _ in self.methods)

    @classmethod
    def parse(cls, args, sim, variables):
        methods, k = [], 0
        while k < len(args):
            w = args[k]
            if w == "weight":
                if k + 1 >= len(args):
                    raise MdgpuError("Illegal balance weight command")
                kind, rest = args[k + 1], args[k + 2:]
                if kind not in ("group", "time", "neigh", "var", "store"):
                    raise MdgpuError(f"Unknown (fix) balance weight method: {kind}")
                if kind == "group":
                    if len(rest) < 3:
                        raise MdgpuError("Illegal balance weight command")
                    num = integer(rest[0])
                    if num < 1 or 2 * num + 1 > len(rest):
                        raise MdgpuError("Illegal balance weight command")
                    pairs = []
                    for i in range(num):
                        g = rest[2 * i + 1]
                        if not sim.groups.exists(g):
                            raise MdgpuError(f"Unknown group in balance weight command: {g}")
                        f = number(rest[2 * i + 2])
                        if f <= 0.0:
                            raise MdgpuError("Illegal balance weight command")
                        pairs.append((g, sim.groups.bit(g), f))
                    methods.append(("group", pairs))
                    k += 3 + 2 * num
                    continue
                if not rest:
                    raise MdgpuError("Illegal balance weight command")
                if kind == "time":
                    f = number(rest[0])
                    if f <= 0.0:
                        raise MdgpuError("Illegal balance weight command")
                    methods.append(("time", f))
                elif kind == "neigh":
                    methods.append(("neigh", number(rest[0])))  # LAMMPS takes any factor here
                elif kind == "var":
                    if not variables.exists(rest[0]):
                        raise MdgpuError("Variable name for balance weight does not exist")
                    if not variables.is_atom_style(rest[0]):
                        raise MdgpuError("Variable for balance weight has invalid style")
                    methods.append(("var", rest[0]))
                elif kind == "store":
                    arr = sim.state.custom.get("d_" + rest[0])
                    if arr is None or arr.ndim != 1:
                        raise MdgpuError("Balance weight store vector does not exist")
                    methods.append(("store", rest[0]))
                else:
                    raise MdgpuError(f"Unknown (fix) balance weight method: {kind}")
                k += 3
            elif w == "sort":
                if k + 1 >= len(args):
                    raise MdgpuError("Illegal balance sort command: missing argument(s)")
                logical(args[k + 1])  # message order of a one-process migration: nothing to sort
                k += 2
            elif w == "out":
                raise NotSupportedError("balance out (the sub-domain file) is not supported by mdgpu")
            elif w == "old":
                k += 1
            else:
                raise MdgpuError(f"Unknown (fix) balance keyword {w}")
        return cls(methods)

    def init(self, flag):
        """LAMMPS's init_imbalance: at a fix's run set-up the time weight restarts its clock."""
        if flag:
            self.last_time = 0.0

    def compute(self, sim, variables):
        """The weights of the atoms (storage order); ``weight store`` writes them to its d_name."""
        st = sim.state
        n = st.natoms
        w = np.ones(n)
        for kind, p in self.methods:
            if kind == "group":
                for _, bit, f in p:
                    w[(st.mask & bit) != 0] *= f
            elif kind == "time":
                stats = getattr(sim, "stats", None)
                timers = getattr(stats, "timers", {}) if stats is not None else {}
                cost = timers.get("Pair", 0.0) + timers.get("Neigh", 0.0) - self.last_time
                if cost <= 0.0:
                    continue
                if p == 1.0 and n:
                    w *= cost / n
                self.last_time += cost
            elif kind == "neigh" and p > 0.0:
                count = getattr(sim.backend, "neighbor_count", lambda: 0)()
                if not count:
                    sim.reporter.warning(sim, "Balance weight neigh skipped b/c no suitable list found")
                    continue
                if p == 1.0 and n:
                    w *= count / n
            elif kind == "var":
                sim.backend.sync_to_host(st)
                vals = np.asarray(variables.evaluate_atom(p), dtype=np.float64)
                if np.any(vals <= 0.0):
                    raise MdgpuError("Balance weight <= 0.0")
                w *= vals
            elif kind == "store":
                st.custom["d_" + p] = w.copy()
        return w

    def info(self):
        """LAMMPS's lines naming each weight method, in order."""
        lines = []
        for kind, p in self.methods:
            if kind == "group":
                lines.append("  group weights:" + "".join(f" {g}={_g(f)}" for g, _, f in p))
            elif kind == "time":
                lines.append(f"  time weight factor: {_g(p)}")
            elif kind == "neigh" and p > 0.0:
                lines.append(f"  neighbor weight factor: {_g(p)}")
            elif kind == "var":
                lines.append(f"  weight variable: {p}")
            elif kind == "store":
                lines.append(f"  storing weight in atom property d_{p}")
        return lines


def imbalance(weights):
    """(imbalance factor, maximal load per process) of one process."""
    return 1.0, float(np.sum(weights))


def check_shift(bstr, dimension, prefix):
    """LAMMPS's checks of a shift dimension string (x, y, z each at most once, no z in 2-D)."""
    if len(bstr) > 3 or any(c not in "xyz" for c in bstr) or len(set(bstr)) != len(bstr) or \
            (dimension == 2 and "z" in bstr):
        raise MdgpuError(f"{prefix} shift string {bstr} is invalid")
