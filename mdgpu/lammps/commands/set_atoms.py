"""``set``: per-atom values of selected atoms, with LAMMPS's keywords, checks and log lines.

All keywords are parsed before any is applied and the atoms are selected once, after
parsing (as LAMMPS); each keyword then acts on the selection in turn. Random keywords draw
as LAMMPS: ``type/fraction`` from a RanPark reseeded by each atom's coordinates (the same
atoms whatever the storage order), ``type/ratio`` and ``type/subset`` from RanMars's
``select_subset`` over the selected atoms in LAMMPS's storage order (Simulation.stream_order).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from ...errors import MdgpuError, NotSupportedError
from ..random_mars import RanMars
from ..random_park import reset, uniform
from .common import _finite, _int, type_bounds

# Per-atom properties LAMMPS's set knows that atom_style atomic has none of: LAMMPS refuses them.
NOT_ATOMIC = set("""
angle angmom bond cc charge density density/disc diameter dihedral dipole dipole/random dpd/theta
edpd/cv edpd/temp epsilon improper length mass mol omega quat quat/random radius/electron shape
smd/contact/radius smd/mass/density sph/cv sph/e sph/rho spin spin/atom spin/random spin/atom/random
spin/electron temperature theta theta/random tri volume
""".split())
NVALUES = {"type": 1, "type/fraction": 3, "type/ratio": 3, "type/subset": 3, "x": 1, "y": 1, "z": 1,
           "vx": 1, "vy": 1, "vz": 1, "image": 3}


@njit(cache=True)
def _fraction_draws(x, seed, out):
    # one RanPark per atom, reseeded from the seed and the atom's three coordinates
    state = np.zeros(2, dtype=np.int64)
    base = np.array([seed], dtype=np.int32).view(np.uint8)
    coord = np.zeros(3)
    for i in range(x.shape[0]):
        coord[0] = x[i, 0]
        coord[1] = x[i, 1]
        coord[2] = x[i, 2]
        reset(state, base, coord.view(np.uint8))
        out[i] = uniform(state)


def select_subset(rng: RanMars, ntarget: int, n: int) -> np.ndarray:
    """LAMMPS's RanMars::select_subset on one process: marks exactly ``ntarget`` of ``n``
    items by passes that flip the marks of the pass's active items with probability
    thresh; each pass keeps as active only the items it visited, in visiting order."""
    mark = np.zeros(n, dtype=np.int8)
    active = [np.arange(n), np.zeros(0, dtype=np.int64)]
    nmark = 0
    for _ in range(100000):
        if nmark == ntarget:
            return mark.astype(bool)
        mode = 0 if ntarget > nmark else 1  # 0: add marks, 1: remove marks
        items = active[mode]
        thresh = (abs(ntarget - nmark) / len(items)) if len(items) else 0.99
        thresh = min(max(thresh, 0.01), 0.99)
        if len(items):
            flip = rng.uniform(len(items)) < thresh
            mark[items[flip]] = 1 - mode
            nflip = int(flip.sum())
            now = mark[items]
            active = [items[now == 0], items[now == 1]]
        else:
            nflip = 0
        nmark += nflip if mode == 0 else -nflip
    raise MdgpuError("set type/subset: the random selection did not converge")


def _id_bounds(word):
    """LAMMPS's bounds syntax for atom IDs: N, *, N*, *M, N*M."""
    if "*" in word:
        left, _, right = word.partition("*")
        lo = _int(left, "atom ID range") if left else 1
        hi = _int(right, "atom ID range") if right else 2 ** 63 - 1
    else:
        lo = hi = _int(word, "atom ID")
    if lo < 1 or lo > hi:
        raise MdgpuError(f"invalid atom ID range {word}")
    return lo, hi


class SetCommands:
    def cmd_set(self, args):
        st = self.sim.state
        if st is None:
            raise MdgpuError("set command before the simulation box is defined")
        if st.natoms == 0:
            raise MdgpuError("set command on a system without atoms")
        if len(args) < 4:
            raise MdgpuError("missing arguments (usage: set atom|type|group|region ID keyword values ...)")
        style, sid = args[0], args[1]
        if style == "atom":
            lo, hi = _id_bounds(sid)
            select = lambda: (st.ids >= lo) & (st.ids <= hi)  # noqa: E731
        elif style == "type":
            lo, hi = type_bounds(sid, st.ntypes)
            select = lambda: (st.types >= lo) & (st.types <= hi)  # noqa: E731
        elif style == "group":
            if not self.sim.groups.exists(sid):
                raise MdgpuError(f"could not find set group ID {sid}")
            bit = self._group(sid)
            select = lambda: st.in_group(bit)  # noqa: E731
        elif style == "region":
            if sid not in self.regions:
                raise MdgpuError(f"set region {sid} does not exist")
            region = self.regions[sid]
            select = lambda: region.contains(st.x)  # noqa: E731
        elif style == "mol":
            raise MdgpuError("cannot use set mol with no molecule IDs defined (atom_style atomic)")
        else:
            raise MdgpuError(f"unknown set style {style} (atom, type, group, region)")
        actions = self._set_actions(args[2:], st)
        self.out.print("Setting atom values ...")
        self.sim.backend.sync_to_host(st)
        sel = select()
        counts = [(key, fn(sel)) for key, fn in actions]
        for key, n in counts:
            self.out.print(f"  {int(sel.sum()) if n is None else n} settings made for {key}")

    def _set_actions(self, args, st):
        """Parse every keyword first (LAMMPS refuses a bad one before setting anything);
        returns (keyword, apply(selection) -> count or None for the selection's size)."""
        actions = []
        k = 0
        while k < len(args):
            key = args[k]
            if key in NOT_ATOMIC:
                raise MdgpuError(f"cannot set attribute {key} for atom style atomic")
            if key.startswith(("i_", "d_", "i2_", "d2_")):  # fix property/atom values
                if k + 1 >= len(args):
                    raise MdgpuError(f"missing values for set keyword {key}")
                actions.append((key, self._set_custom(key, args[k + 1], st)))
                k += 2
                continue
            if key not in NVALUES:
                raise MdgpuError(f"unrecognized set keyword {key}")
            vals = args[k + 1:k + 1 + NVALUES[key]]
            if len(vals) < NVALUES[key]:
                raise MdgpuError(f"missing values for set keyword {key}")
            for v in vals:
                if v.startswith("v_") and key not in ("x", "y", "z", "vx", "vy", "vz"):
                    raise NotSupportedError(f"set {key} with an atom-style variable ({v}) is not supported by mdgpu")
            actions.append((key, self._set_action(key, vals, st)))
            k += 1 + NVALUES[key]
        return actions

    def _set_custom(self, key, word, st):
        """set i_name / d_name / i2_name[k] / d2_name[k] VALUE (a number or v_ atom-style
        variable), with LAMMPS's checks of the property's kind and shape."""
        import re
        m = re.match(r"^([id])(2?)_([A-Za-z0-9_]+?)(?:\[(\d+)\])?$", key)
        if m is None:
            raise MdgpuError(f"Set keyword or custom property {key} does not exist")
        kind, is_array, name, col = m.groups()
        what = "integer" if kind == "i" else "double"
        arr = st.custom.get(f"{kind}_{name}")
        if arr is None:
            other = st.custom.get(f"{'d' if kind == 'i' else 'i'}_{name}")
            if other is None:
                raise MdgpuError(f"Set keyword or custom property {name} does not exist")
            raise MdgpuError(f"Set command custom property {name} is not {what}")
        if is_array and arr.ndim == 1:
            raise MdgpuError(f"Set command custom {what} property {name} is not an array")
        if (not is_array and arr.ndim == 2) or (is_array and col is None):
            raise MdgpuError(f"Set command custom {what} property {name} is not a vector")
        if is_array and (col is None or not 1 <= int(col) <= arr.shape[1]):
            raise MdgpuError(f"Set command per-atom custom {what} array {name} is accessed out-of-range")
        index = (slice(None), int(col) - 1) if is_array else (slice(None),)
        if word.startswith("v_"):
            vname = word[2:]
            if not self.vars.exists(vname):
                raise MdgpuError(f"Variable name {word} for set command does not exist")
            if not self.vars.is_atom_style(vname):
                raise MdgpuError(f"Variable {word} for set command is invalid style")

            def apply(sel):
                vals = np.asarray(self.vars.evaluate_atom(vname), dtype=np.float64)[sel]
                col_view = st.custom[f"{kind}_{name}"][index]
                col_view[sel] = vals.astype(np.int32) if kind == "i" else vals
            return apply
        value = _int(word, "custom property") if kind == "i" else _finite(word, f"set {key}")

        def apply(sel):
            st.custom[f"{kind}_{name}"][index][sel] = value
        return apply

    def _set_action(self, key, vals, st):
        def new_type(word):
            t = _int(word, "atom type")
            if not 1 <= t <= st.ntypes:
                raise MdgpuError(f"invalid atom type {t} in set command (1-{st.ntypes})")
            return t

        if key == "type":
            t = new_type(vals[0])

            def apply(sel):
                st.types[sel] = t
            return apply
        if key in ("x", "y", "z", "vx", "vy", "vz"):
            d = "xyz".index(key[-1])
            arr = "v" if key.startswith("v") else "x"
            if vals[0].startswith("v_"):  # an atom-style variable, evaluated when set
                name = vals[0][2:]
                if not self.vars.exists(name):
                    raise MdgpuError(f"Variable name {vals[0]} for set command does not exist")
                if not self.vars.is_atom_style(name):
                    raise MdgpuError(f"Variable {vals[0]} for set command is invalid style")

                def apply(sel):
                    getattr(st, arr)[sel, d] = self.vars.evaluate_atom(name)[sel]
                return apply
            value = _finite(vals[0], f"set {key}")

            def apply(sel):
                getattr(st, arr)[sel, d] = value
            return apply
        if key == "image":
            flags = [None if w == "NULL" else _int(w, "image flag") for w in vals]
            for d, f in enumerate(flags):
                if f and not st.box.periodic[d]:
                    raise MdgpuError("cannot set a non-zero image flag for a non-periodic dimension")

            def apply(sel):
                for d, f in enumerate(flags):
                    if f is not None:
                        st.image[sel, d] = f
            return apply
        t = new_type(vals[0])
        seed = _int(vals[2], "random seed")
        if key == "type/subset":
            nsubset = _int(vals[1], "subset size")
            if nsubset < 0:
                raise MdgpuError(f"invalid subset size {nsubset} in set command")
        else:
            fraction = _finite(vals[1], "fraction")
            if not 0.0 <= fraction <= 1.0:
                raise MdgpuError(f"invalid fraction {vals[1]} in set command (0-1)")
        if seed <= 0:
            raise MdgpuError(f"invalid random number seed {seed} in set command")

        if key == "type/fraction":
            def apply(sel):
                idx = np.flatnonzero(sel)
                r = np.empty(len(idx))
                if len(idx):
                    _fraction_draws(np.ascontiguousarray(st.x[idx]), seed, r)
                chosen = idx[r <= fraction]
                st.types[chosen] = t
                return len(chosen)
            return apply

        def apply(sel):
            order = self.sim.stream_order()
            eligible = order[sel[order]]  # selected atoms in LAMMPS's storage order
            n = len(eligible)
            target = int(fraction * n) if key == "type/ratio" else nsubset
            if target > n:
                raise MdgpuError(f"set type/subset value {target} exceeds the {n} eligible atoms")
            flag = select_subset(RanMars(seed), target, n)
            st.types[eligible[flag]] = t
            return int(flag.sum())
        return apply
