"""Per-type masses, groups and velocities."""
from __future__ import annotations

import numpy as np

from ...errors import MdgpuError, NotSupportedError
from ..velocity import (Bias, rescale, scale_to, velocity_create, velocity_ramp, velocity_set, zero_momentum,
                        zero_rotation)
from ...parse import nargs
from .common import _check_args, _finite, _int, _yesno, type_bounds

LOGICAL = ("<", "<=", ">", ">=", "==", "!=", "<>")
DIMS = {"x": 0, "y": 1, "z": 2}
VDIMS = {"vx": 0, "vy": 1, "vz": 2}


def _int_list_members(values, args, what):
    """Membership of ``values`` in LAMMPS's list syntax: entries A, A:B, A:B:C, or a logical
    test (< <= > >= == != A, <> A B)."""
    if not args:
        raise MdgpuError(f"missing {what} list")
    if args[0] in LOGICAL:
        op = args[0]
        need = 3 if op == "<>" else 2
        _check_args(args, need, f"group NAME {what} {op} VALUE")
        a = _int(args[1], what)
        if op == "<>":
            b = _int(args[2], what)
            return (values >= a) & (values <= b)
        return {"<": values < a, "<=": values <= a, ">": values > a, ">=": values >= a,
                "==": values == a, "!=": values != a}[op]
    sel = np.zeros(len(values), dtype=bool)
    for word in args:
        parts = word.split(":")
        if len(parts) == 1 and "*" in word:  # LAMMPS also accepts the wildcard form A*B
            parts = [p if p else None for p in word.split("*")]
            lo = _int(parts[0], what) if parts[0] else values.min(initial=1)
            hi = _int(parts[1], what) if parts[1] else values.max(initial=0)
            sel |= (values >= lo) & (values <= hi)
            continue
        if len(parts) > 3:
            raise MdgpuError(f"invalid {what} range {word!r}")
        nums = [_int(p, what) for p in parts]
        lo, hi = nums[0], nums[1] if len(nums) > 1 else nums[0]
        step = nums[2] if len(nums) > 2 else 1
        if step <= 0:
            raise MdgpuError(f"invalid {what} range {word!r}: increment must be positive")
        sel |= (values >= lo) & (values <= hi) & ((values - lo) % step == 0)
    return sel


class AtomCommands:
    def cmd_mass(self, args):
        nargs(args, 2, "mass")
        st = self._need_box()
        lo, hi = type_bounds(args[0], st.ntypes)
        m = _finite(args[1], "mass")
        if m <= 0.0:
            raise MdgpuError(f"mass must be positive, got {args[1]}")
        st.mass[lo:hi + 1] = m
        st.mass_set[lo:hi + 1] = True

    def cmd_group(self, args):
        _check_args(args, 2, "group NAME type|id|region|delete|union|subtract|intersect ...")
        st = self._need_box()
        name, style, rest = args[0], args[1], args[2:]
        groups = self.sim.groups
        if style == "delete":
            if rest:
                raise MdgpuError("Illegal group delete command: too many arguments")
            groups.delete(name, st)
            return
        if name == "all":
            raise MdgpuError("cannot redefine group all")
        if style == "type":
            sel = _int_list_members(st.types, rest, "type")
        elif style == "id":
            sel = _int_list_members(st.ids, rest, "id")
        elif style == "region":
            _check_args(rest, 1, "group NAME region REGION")
            sel = self._region(rest[0]).contains(st.x)
        elif style == "empty":
            if rest:
                raise MdgpuError("Illegal group empty command")
            sel = np.zeros(st.natoms, dtype=bool)
        elif style in ("union", "subtract", "intersect"):
            if len(rest) < (1 if style == "union" else 2):  # LAMMPS: intersect and subtract take two
                raise MdgpuError(f"Illegal group {style} command: missing argument(s)")
            masks = [st.in_group(groups.bit(g)) for g in rest]
            if style == "union":
                sel = np.logical_or.reduce(masks)
            elif style == "intersect":
                sel = np.logical_and.reduce(masks)
            else:
                sel = masks[0] & ~np.logical_or.reduce(masks[1:])
        elif style in ("molecule", "variable", "include", "dynamic", "static", "clear"):
            raise NotSupportedError(f"group style {style} is not supported by mdgpu")
        else:
            raise MdgpuError(f"unknown group style {style}")
        bit = groups.create(name)
        st.mask[sel] |= bit
        self.out.print(f"{int(st.in_group(bit).sum())} atoms in group {name}")

    def _velocity_variable(self, word):
        """velocity set v_name: an equal-style variable's value (a number) or an atom-style
        variable's values (one per atom), evaluated now."""
        name = word[2:]
        if not self.vars.exists(name):
            raise MdgpuError(f"Variable name {name} for velocity command does not exist")
        if self.vars.is_equal_style(name):  # unscaled as an atom-style one (LAMMPS's)
            return np.full(self.sim.state.natoms, self.vars.equal(name))
        if self.vars.is_atom_style(name):
            return self.vars.evaluate_atom(name)
        raise MdgpuError("Variable for velocity set is invalid style")

    def _velocity_options(self, args, style):
        opts = {"dist": "uniform", "loop": "all", "mom": True, "rot": False, "sum": False, "units": "lattice",
                "temp": None, "bias": False}
        k = 0
        while k < len(args):
            key = args[k]
            if k + 1 >= len(args):
                raise MdgpuError(f"missing value for velocity keyword {key}")
            val = args[k + 1]
            if key == "dist":
                if val not in ("uniform", "gaussian"):
                    raise MdgpuError(f"expected uniform or gaussian, got {val!r}")
                opts["dist"] = val
            elif key == "loop":
                if val not in ("all", "local", "geom"):
                    raise MdgpuError(f"expected all, local or geom, got {val!r}")
                opts["loop"] = val
            elif key in ("mom", "rot", "sum"):
                opts[key] = _yesno(val, key)
            elif key == "units":
                if val not in ("box", "lattice"):
                    raise MdgpuError(f"expected box or lattice, got {val!r}")
                opts["units"] = val
            elif key == "temp":
                from .computes import thermo_computes
                comp = thermo_computes(self.sim).get(val)
                if comp is None:
                    raise MdgpuError(f"Could not find velocity temperature compute ID: {val}")
                if not comp.tempflag:
                    raise MdgpuError(f"Velocity temperature compute {val} does not compute temperature")
                opts["temp"] = comp
            elif key == "bias":
                opts["bias"] = _yesno(val, key)
            elif key == "rigid":
                raise NotSupportedError(f"velocity keyword {key} is not supported by mdgpu")
            else:
                raise MdgpuError(f"unknown velocity keyword {key}")
            k += 2
        if opts["bias"] and opts["temp"] is None:
            raise MdgpuError("Cannot use velocity bias command without temp keyword")
        if opts["bias"] and not opts["temp"].tempbias:
            raise MdgpuError("Velocity temperature ID does calculate a velocity bias")
        if opts["sum"] and style in ("create", "scale"):
            raise NotSupportedError(f"velocity {style} with sum yes is not supported by mdgpu")
        return opts

    def _velocity_scale(self, units):
        return np.ones(3) if units == "box" else self._lattice_scale("velocity")

    def _velocity_temp(self, opts, group):
        """The ``temp`` compute, set up as LAMMPS's init/setup before use (its dof now), with
        LAMMPS's warning when its group is not the velocity group."""
        comp = opts["temp"]
        if comp is None:
            return None
        if comp.group != group:
            self.sim.reporter.warning(self.sim, "Mismatch between velocity and compute groups")
        comp.dof_compute(self.sim)
        return comp

    def cmd_velocity(self, args):
        _check_args(args, 2, "velocity GROUP create|set|scale|ramp|zero ...")
        st = self._need_box()
        sel = st.in_group(self.sim.groups.bit(args[0]))
        style = args[1]
        for tp in np.unique(st.types):
            if not st.mass_set[tp]:
                raise MdgpuError(f"mass is not set for atom type {tp}")
        if style == "create":
            _check_args(args, 4, "velocity GROUP create T SEED")
            t = _finite(args[2], "temperature")
            seed = _int(args[3], "random seed")
            o = self._velocity_options(args[4:], style)
            comp, temperature, bias = self._velocity_temp(o, args[0]), None, None
            if comp is not None and o["bias"]:
                comp.compute_scalar(self.sim)
                bias = Bias(comp, self.sim)  # the thermal part is then measured by a plain temp
            elif comp is not None:
                def temperature():
                    return comp.compute_scalar(self.sim)
            velocity_create(st, t, seed, dist=o["dist"], loop=o["loop"], mom=o["mom"], rot=o["rot"], sel=sel,
                            storage_order=self.sim.stream_order(), units=self.sim.units,
                            temperature=temperature, bias=bias)
        elif style == "set":
            _check_args(args, 5, "velocity GROUP set VX VY VZ")
            values = [None if w == "NULL" else self._velocity_variable(w) if w.startswith("v_")
                      else _finite(w, "velocity") for w in args[2:5]]
            o = self._velocity_options(args[5:], style)
            velocity_set(st, sel, values, self._velocity_scale(o["units"]) if any(
                v is not None for v in values) else np.ones(3), o["sum"])
        elif style == "scale":
            _check_args(args, 3, "velocity GROUP scale T")
            t = _finite(args[2], "temperature")
            if t < 0.0:
                raise MdgpuError(f"temperature must not be negative, got {args[2]}")
            o = self._velocity_options(args[3:], style)
            comp = self._velocity_temp(o, args[0])
            if comp is None:
                scale_to(st, sel, t, what="current", units=self.sim.units)
            else:
                t_now = comp.compute_scalar(self.sim)
                bias = Bias(comp, self.sim) if o["bias"] else None
                if bias is not None:
                    bias.remove()
                rescale(st, sel, t_now, t)
                if bias is not None:
                    bias.restore()
        elif style == "ramp":
            _check_args(args, 8, "velocity GROUP ramp VDIM VLO VHI DIM CLO CHI")
            if args[2] not in VDIMS:
                raise MdgpuError(f"expected vx, vy or vz, got {args[2]!r}")
            if args[5] not in DIMS:
                raise MdgpuError(f"expected x, y or z, got {args[5]!r}")
            vdim, cdim = VDIMS[args[2]], DIMS[args[5]]
            o = self._velocity_options(args[8:], style)
            scale = self._velocity_scale(o["units"])
            vlo, vhi = (_finite(a, "ramp velocity") * scale[vdim] for a in args[3:5])
            clo, chi = (_finite(a, "ramp coordinate") * scale[cdim] for a in args[6:8])
            if chi == clo:
                raise MdgpuError("ramp coordinates must differ")
            velocity_ramp(st, sel, vdim, vlo, vhi, cdim, clo, chi, o["sum"])
        elif style == "zero":
            _check_args(args, 3, "velocity GROUP zero linear|angular")
            self._velocity_options(args[3:], style)
            if args[2] == "linear":
                zero_momentum(st, sel)
            elif args[2] == "angular":
                zero_rotation(st, sel)
            else:
                raise MdgpuError(f"expected linear or angular, got {args[2]!r}")
        else:
            raise MdgpuError(f"unknown velocity style {style}")
