"""Thermo output and dumps."""
from __future__ import annotations

from ...errors import MdgpuError, NotSupportedError
from .. import dump as dumps
from .. import log as lmplog
from ...parse import illegal
from ..thermo_output import parse_reference
from .common import THERMO_UNSUPPORTED_PREFIX, _check_args, _int, _yesno


class OutputCommands:
    def cmd_thermo(self, args):
        illegal(args, 1, 1, "thermo")
        n = _int(args[0], "thermo interval")
        if n < 0:
            raise MdgpuError(f"thermo interval must not be negative, got {n}")
        self.sim.thermo_settings.every = n

    def cmd_thermo_style(self, args):
        _check_args(args, 1, "thermo_style one|custom KEYWORDS")
        # LAMMPS makes a new Thermo: thermo_modify temp/press go back to thermo's own computes
        self.sim.reporter.__dict__.pop("temp_id", None)
        self.sim.reporter.__dict__.pop("press_id", None)
        if args[0] == "one":
            self.sim.thermo_settings.keywords = lmplog.ONE
            return
        if args[0] != "custom":
            raise NotSupportedError(f"thermo_style {args[0]} is not supported by mdgpu (one or custom)")
        _check_args(args, 2, "thermo_style custom KEYWORDS")
        args = [args[0]] + [k for kw in args[1:] for k in self._expand_thermo_wildcard(kw)]
        for kw in args[1:]:
            if kw.startswith("v_"):
                continue  # checked when evaluated, as LAMMPS (the variable may be defined later)
            if kw.startswith(("c_", "f_")) and "[*" not in kw and parse_reference(kw) is not None:
                continue  # checked at the run's set-up, as LAMMPS (the compute may come later)
            if kw not in lmplog.THERMO_KEYWORDS:
                if kw.startswith(THERMO_UNSUPPORTED_PREFIX):
                    raise NotSupportedError(f"thermo keyword {kw} is not supported by mdgpu")
                raise MdgpuError(f"unknown thermo keyword {kw}")
        self.sim.thermo_settings.keywords = tuple(args[1:])

    def _expand_thermo_wildcard(self, kw):
        """c_ID[*] / f_ID[n*m] as LAMMPS's expand_args: one keyword per entry of the global
        vector of a compute or fix that exists now; LAMMPS's refusal otherwise."""
        import re
        m = re.match(r"^([cf])_([A-Za-z0-9_]+)\[(\d*)\*(\d*)\]$", kw)
        if m is None:
            return [kw]
        from .computes import thermo_computes
        kind, rid = m.group(1), m.group(2)
        if kind == "c":
            obj = thermo_computes(self.sim).get(rid)
            n = obj.size_vector if obj is not None and obj.vector_flag else 0
        else:
            obj = next((f for f in self.sim.fixes if f.id == rid), None)
            n = int(getattr(obj, "size_vector", 0) or 0) if obj is not None else 0
        if n == 0:
            raise MdgpuError(f"Unknown keyword '{kw}' in thermo_style custom command")
        lo = int(m.group(3)) if m.group(3) else 1
        hi = int(m.group(4)) if m.group(4) else n
        return [f"{kind}_{rid}[{k}]" for k in range(max(lo, 1), min(hi, n) + 1)]

    def cmd_thermo_modify(self, args):
        _check_args(args, 2, "thermo_modify norm yes|no")
        k = 0
        while k < len(args):
            key = args[k]
            if k + 1 >= len(args):
                raise MdgpuError(f"missing value for thermo_modify keyword {key}")
            if key == "norm":
                self.sim.thermo_settings.norm = _yesno(args[k + 1], key)
            elif key == "flush":
                # Every line (so every thermo row) reaches screen and log at once: a kill -9
                # then loses nothing printed (LAMMPS flushes after each row).
                self.sim.output.flush_lines = _yesno(args[k + 1], key)
            elif key == "lost":
                if args[k + 1] not in ("error", "warn", "ignore"):
                    raise MdgpuError(f"Unknown thermo_modify lost argument: {args[k + 1]}")
                self.sim.thermo_settings.lost = args[k + 1]
            elif key in ("temp", "press"):
                self._thermo_modify_compute(key, args[k + 1])
            elif key in ("lost/bond", "warn", "line", "format", "every", "colname", "triclinic/general"):
                raise NotSupportedError(f"thermo_modify keyword {key} is not supported by mdgpu")
            else:
                raise MdgpuError(f"unknown thermo_modify keyword {key}")
            k += 2

    def _thermo_modify_compute(self, key, cid):
        """thermo_modify temp|press ID (LAMMPS's Thermo::modify_params): a new temperature
        also becomes the temperature of thermo's pressure compute."""
        from .computes import thermo_computes
        from ..thermo_output import thermo_compute
        sim = self.sim
        computes = thermo_computes(sim)
        comp = computes.get(cid)
        what = "temperature" if key == "temp" else "pressure"
        if comp is None:
            raise MdgpuError(f"Could not find thermo_modify {what} compute {cid}")
        if not (comp.tempflag if key == "temp" else comp.pressflag):
            raise MdgpuError(f"Thermo_modify compute {cid} does not compute {what}")
        if key == "temp":
            if comp.group != "all":
                sim.reporter.warning(sim, "Temperature for thermo pressure is not for group all")
            sim.reporter.temp_id = cid
            press = thermo_compute(sim, "press") if sim.reporter.press_id in computes else None
            if press is not None and hasattr(press, "reset_extra_compute_fix"):
                press.reset_extra_compute_fix(cid)
        else:
            sim.reporter.press_id = cid

    def cmd_dump(self, args):
        _check_args(args, 5, "dump ID all atom|custom|dcd N FILE ...")
        st = self._need_box()
        did, group, style = args[0], args[1], args[2]
        bit = self._group(group)
        every = _int(args[3], "dump interval")
        if every <= 0:
            raise MdgpuError(f"Invalid dump frequency {every}")
        path = args[4]
        if any(d.id == did for d in self.sim.dumps):
            raise MdgpuError(f"dump ID {did} is already in use (undump it first)")
        if style == "atom":
            if len(args) > 5:
                raise MdgpuError("dump atom takes no field list")
            d = dumps.TextDump(did, every, path, ["id", "type", "xs", "ys", "zs"], "atom", self.protect)
        elif style == "custom":
            _check_args(args, 6, "dump ID all custom N FILE FIELDS")
            d = dumps.TextDump(did, every, path, args[5:], "custom", self.protect, sim=self.sim)
        elif style == "dcd":
            if len(args) > 5:
                raise MdgpuError("dump dcd takes no field list")
            d = dumps.DCDDump(did, every, path, self.sim.dt, self.protect)
        elif style == "xtc":
            if len(args) != 5:
                raise MdgpuError("Illegal dump xtc command")
            from ..dump_xtc import XTCDump
            d = XTCDump(did, every, path, self.sim, self.protect,
                        warn=lambda text: self.sim.reporter.warning(self.sim, text))
        elif style == "h5md":
            if len(args) < 6:
                raise MdgpuError("Illegal dump h5md command")
            from ..dump_h5md import H5MDDump
            d = H5MDDump(did, every, path, args[5:], group, self.sim, self.protect)
        elif style == "local":
            _check_args(args, 6, "dump ID all local N FILE FIELDS")
            d = dumps.LocalDump(did, every, path, args[5:], self.protect, sim=self.sim)
        elif style in ("xyz", "netcdf", "image", "movie", "cfg", "yaml", "grid"):
            raise NotSupportedError(f"dump style {style} is not supported by mdgpu")
        else:
            raise MdgpuError(f"unknown dump style {style}")
        del st
        d.bit = bit
        self.sim.dumps.append(d)

    def _dump(self, did):
        for d in self.sim.dumps:
            if d.id == did:
                return d
        raise MdgpuError(f"could not find dump ID {did}")

    def cmd_dump_modify(self, args):
        _check_args(args, 3, "dump_modify ID sort id|off")
        d = self._dump(args[0])
        k = 1
        while k < len(args):
            key = args[k]
            if k + 1 >= len(args):
                raise MdgpuError(f"missing value for dump_modify keyword {key}")
            if key == "sort":
                if hasattr(d, "modify"):
                    d.modify(key, args[k + 1:])
                if args[k + 1] not in ("id", "off"):
                    raise NotSupportedError(f"dump_modify sort {args[k + 1]} is not supported by mdgpu (id or off)")
                if d.style == "dcd" and args[k + 1] == "off":
                    raise MdgpuError("dump dcd is always sorted by id")
                d.sort_id = args[k + 1] == "id"
            elif key == "format":
                if d.style == "dcd":
                    raise MdgpuError("dump dcd has no text format")
                kind = args[k + 1]
                if kind == "none":
                    d.formats = {}
                    k += 2
                    continue
                if kind not in ("line", "int", "float"):
                    raise NotSupportedError(f"dump_modify format {kind} is not supported by mdgpu (line, int, float, none)")
                if k + 2 >= len(args):
                    raise MdgpuError(f"missing format string for dump_modify format {kind}")
                d.set_format(kind, args[k + 2])
                k += 3
                continue
            elif key == "every":
                n = _int(args[k + 1], "dump_modify every")
                if n <= 0:
                    raise MdgpuError("Illegal dump_modify command")
                d.every = n
            elif key == "first":
                d.first = _yesno(args[k + 1], key)
            elif key == "thresh":
                if d.style != "custom":
                    raise MdgpuError(f"Dump_modify thresh is not allowed for dump {d.style}")
                if args[k + 1] == "none":
                    d.add_threshold(None, None, None)
                    k += 2
                    continue
                if k + 3 >= len(args):
                    raise MdgpuError("Illegal dump_modify command")
                d.add_threshold(args[k + 1], args[k + 2], args[k + 3])
                k += 4
                continue
            else:
                used = d.modify(key, args[k + 1:]) if hasattr(d, "modify") else 0
                if not used:
                    raise NotSupportedError(f"dump_modify keyword {key} is not supported by mdgpu")
                k += 1 + used
                continue
            k += 2

    def cmd_undump(self, args):
        _check_args(args, 1, "undump ID")
        d = self._dump(args[0])
        d.close()
        self.sim.dumps.remove(d)
