"""Argument parsing shared by style classes and commands: numbers, flags and type ranges,
with one-line :class:`MdgpuError` messages (the script runner adds file, line and command).

Numbers follow LAMMPS's ``utils::numeric`` / ``inumeric`` / ``bnumeric`` / ``tnumeric``: a
word is a number only if it is entirely decimal digits with an optional sign, point and
exponent, so ``1_0``, ``10abc``, ``1e``, hex, ``inf`` and ``nan`` (which Python's ``float``
and ``int`` accept) are refused with LAMMPS's messages; integers must fit LAMMPS's type
(``int`` and atom ids 32 bits, ``bigint`` 64 bits) and are never truncated."""
from __future__ import annotations

import math
import re

from .errors import MdgpuError

# LAMMPS's utils::is_integer / is_double patterns (a sign, digits, an optional point and an
# exponent with at least one digit).
_INTEGER = re.compile(r"[+-]?[0-9]+\Z")
_DOUBLE = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|[0-9]*\.[0-9]+)(?:[eE][+-]?[0-9]+)?\Z")

INT_MAX = 2**31 - 1   # LAMMPS's int and default tagint (MAXSMALLINT, MAXTAGINT)
BIGINT_MAX = 2**63 - 1


def _where_text(word):
    return "NULL or empty string" if word is None or word == "" else f"'{word}'"


def number(word, what=None):
    """A LAMMPS floating-point parameter (``utils::numeric``); ``what`` is kept for callers."""
    word = None if word is None else str(word)
    if not word or not _DOUBLE.match(word):
        raise MdgpuError(f"Expected floating point parameter instead of {_where_text(word)} "
                         "in input script or data file")
    v = float(word)
    if math.isinf(v):
        raise MdgpuError(f"Floating point number {word} in input script or data file is out of range")
    return v


def finite(word, what=None):
    """As :func:`number` (LAMMPS's numbers are always finite)."""
    return number(word, what)


def _integer(word, lo, hi):
    word = None if word is None else str(word)
    if not word or not _INTEGER.match(word):
        raise MdgpuError(f"Expected integer parameter instead of {_where_text(word)} "
                         "in input script or data file")
    v = int(word)
    if not lo <= v <= hi:
        raise MdgpuError(f"Integer {word} in input script or data file is out of range")
    return v


def integer(word, what=None):
    """A LAMMPS ``int`` parameter (``utils::inumeric``): 32-bit signed."""
    return _integer(word, -INT_MAX - 1, INT_MAX)


def bigint(word, what=None):
    """A step count or timestep (``utils::bnumeric``): 64-bit signed."""
    return _integer(word, -BIGINT_MAX - 1, BIGINT_MAX)


def nargs(args, n, cmd):
    """LAMMPS's ``Illegal CMD command: expected N argument(s) but found M`` for a fixed count."""
    if len(args) != n:
        raise MdgpuError(f"Illegal {cmd} command: expected {n} argument{'s' if n != 1 else ''} "
                         f"but found {len(args)}")


def illegal(args, lo, hi, cmd):
    """LAMMPS's plain ``Illegal CMD command`` unless ``lo <= len(args) <= hi``."""
    if not lo <= len(args) <= hi:
        raise MdgpuError(f"Illegal {cmd} command")


def yesno(word, what):
    if word in ("yes", "no"):
        return word == "yes"
    raise MdgpuError(f"expected yes or no for {what}, got {word!r}")


def logical(word):
    """LAMMPS's utils::logical: yes/on/true/1 or no/off/false/0, with its refusal."""
    if word in ("yes", "on", "true", "1"):
        return True
    if word in ("no", "off", "false", "0"):
        return False
    raise MdgpuError(f"Expected boolean parameter instead of '{word}' in input script or data file")


def type_bounds(word: str, ntypes: int):
    """LAMMPS type ranges: ``3``, ``*``, ``2*``, ``*3``, ``1*3``; returns inclusive (lo, hi)."""
    if "*" in word:
        left, _, right = word.partition("*")
        lo = integer(left, "type range") if left else 1
        hi = integer(right, "type range") if right else ntypes
    else:
        lo = hi = integer(word, "atom type")
    if lo < 1 or hi > ntypes or lo > hi:
        raise MdgpuError(f"atom type {word} is out of range 1-{ntypes}")
    return lo, hi


def check_args(args, n, usage):
    if len(args) < n:
        raise MdgpuError(f"missing arguments (usage: {usage})")


def keywords(args, allowed, usage):
    """Parse ``key value...`` pairs; ``allowed`` maps key -> number of values."""
    out = {}
    k = 0
    while k < len(args):
        key = args[k]
        if key not in allowed:
            raise MdgpuError(f"unknown keyword {key} (usage: {usage})")
        n = allowed[key]
        out[key] = args[k + 1:k + 1 + n]
        if len(out[key]) != n:
            raise MdgpuError(f"missing value for keyword {key}")
        k += 1 + n
    return out
