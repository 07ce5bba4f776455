"""LAMMPS's thermo line layouts: ``thermo_style one|multi|yaml|custom`` with ``thermo_modify
line``, ``format`` and ``colname`` (LAMMPS's Thermo::init / header / compute / footer).

A :class:`ThermoLayout` is built at each run's set-up from the thermo settings; it turns the
values of one output step into LAMMPS's exact text. Formats are C printf conversions (as
LAMMPS's), applied with Python's ``%`` operator after the length modifiers C needs and
Python does not are dropped.
"""
from __future__ import annotations

import re

from ..errors import MdgpuError
from . import log as lmplog

# (float, int) defaults of each line kind (LAMMPS's FORMAT_*_DEFAULT)
DEFAULTS = {"one": ("% -14.8g", "%10d "), "multi": ("%14.4f", "%14d"), "yaml": ("%.15g", "%d")}
MULTI = ("etotal", "ke", "temp", "pe", "ebond", "eangle", "edihed", "eimp", "evdwl", "ecoul", "elong", "press")
YAML = ("step", "temp", "ke", "pe", "ebond", "eangle", "edihed", "eimp", "evdwl", "ecoul", "elong", "press")
STYLE_KEYWORDS = {"one": lmplog.ONE, "multi": MULTI, "yaml": YAML}

# one C conversion: flags, width, precision, length modifier, conversion character
_CONVERSION = re.compile(r"%([-+ #0]*)(\d*)((?:\.\d*)?)(hh|h|ll|l|L|q|j|z|t)?([diouxXeEfFgGcs%aAnp])")
_INT_CONV, _FLOAT_CONV = set("diouxXc"), set("eEfFgG")


def check_format(fmt: str, what: str) -> None:
    """Refuse a format printf could not apply to one number (LAMMPS's would print garbage or
    crash): exactly one numeric conversion besides ``%%``."""
    convs = [m for m in _CONVERSION.finditer(fmt) if m.group(5) != "%"]
    if len(convs) != 1 or convs[0].group(5) not in _INT_CONV | _FLOAT_CONV:
        raise MdgpuError(f"thermo_modify format {what} '{fmt}' must hold exactly one numeric "
                         "printf conversion (d, i, u, x, e, f, g, ...)")


def c_format(fmt: str, value) -> str:
    """printf(fmt, value) for one numeric conversion; the value is passed as the integer or
    double the conversion reads."""
    conv = None

    def strip(m):
        nonlocal conv
        if m.group(5) != "%":
            conv = m.group(5)
        return f"%{m.group(1)}{m.group(2)}{m.group(3)}{m.group(5)}"
    py = _CONVERSION.sub(strip, fmt)
    if conv in _INT_CONV:
        value = int(value)
    elif conv is not None:
        value = float(value)
    return py % value


def column_index(word: str, keywords, what: str) -> int:
    """0-based column of a thermo_modify colname/format argument: a column number (negative
    counts from the end) or a keyword as written in thermo_style (the last one of that name)."""
    n = len(keywords)
    icol = -1
    if re.fullmatch(r"-?\d+", word):
        icol = int(word)
        if icol < 0:
            icol = n + icol + 1
        icol -= 1
    else:
        for k, kw in enumerate(keywords):
            if kw == word:
                icol = k
    if icol < 0 or icol >= n:
        raise MdgpuError(f"Invalid thermo_modify {what} argument: {word}")
    return icol


class ThermoLayout:
    """The printed form of one thermo configuration (fields, names, per-field formats)."""

    def __init__(self, settings, add_volume: bool):
        self.line = settings.line
        keywords = list(settings.keywords)
        # LAMMPS adds a Volume column when the box changes, except for custom styles
        if add_volume and settings.style != "custom":
            keywords.append("vol")
        self.keywords = tuple(keywords)
        colnames = {int(k): v for k, v in settings.colnames.items()}
        self.names = [colnames.get(i, lmplog.header_name(k)) for i, k in enumerate(self.keywords)]
        self.is_int = [lmplog.is_int_keyword(k) for k in self.keywords]
        self.pieces = self._pieces(settings.formats)

    def _pieces(self, formats):
        """Each field's format with its layout decoration (LAMMPS's Thermo::init)."""
        fdef, idef = DEFAULTS[self.line]
        words = formats.get("line", "").split() if "line" in formats else None
        columns = {int(k): v for k, v in formats.items() if k not in ("line", "int", "float")}
        pieces = []
        for i, is_int in enumerate(self.is_int):
            word = None
            if words is not None:
                if i >= len(words):
                    raise MdgpuError(f"thermo_modify format line has {len(words)} words for "
                                     f"{len(self.keywords)} thermo columns")
                word = words[i]
            if i in columns:
                this = columns[i]
            elif not is_int:
                this = formats.get("float") or word or fdef
            else:
                this = formats.get("int") or word or idef
            if self.line == "one":
                piece = this + " "
            elif self.line == "yaml":
                piece = ("  - [" if i == 0 else "") + this + ", "
            else:
                name = self.names[i].replace("%", "%%")
                piece = ("\n" if i % 3 == 0 else "") + f"{name:<8} = {this} "
            pieces.append(piece)
        if self.line == "yaml":
            pieces[-1] += "]"
        else:
            pieces[-1] = pieces[-1][:-1]
        return pieces

    def header(self):
        """The header text (None for multi, which prints none)."""
        if self.line == "multi":
            return None
        if self.line == "yaml":
            return "---\nkeywords: [" + "".join(f"'{n}', " for n in self.names) + "]\ndata:"
        return " ".join(f"{n:^11}" if is_int else f"{n:^14}" for n, is_int in zip(self.names, self.is_int))

    def row(self, values, step: int, cpu: float) -> str:
        """One output step's text (no final newline) from the values in field order."""
        text = ""
        if self.line == "multi":
            text = f"------------ Step {step:14} ----- CPU = {cpu:12.7g} (sec) -------------"
        return text + "".join(c_format(p, v) for p, v in zip(self.pieces, values))

    def footer(self):
        return "..." if self.line == "yaml" else None
