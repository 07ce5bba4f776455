"""Argument parsing shared by style classes and commands: numbers, flags and type ranges,
with one-line :class:`MdgpuError` messages (the script runner adds file, line and command)."""
from __future__ import annotations

import math

from .errors import MdgpuError


def number(word, what):
    try:
        v = float(word)
    except ValueError:
        raise MdgpuError(f"expected a number for {what}, got {word!r}") from None
    if math.isnan(v):
        raise MdgpuError(f"{what} must be a number, got {word!r}")
    return v


def finite(word, what):
    v = number(word, what)
    if math.isinf(v):
        raise MdgpuError(f"{what} must be finite, got {word!r}")
    return v


def integer(word, what):
    try:
        return int(word)
    except ValueError:
        pass
    raise MdgpuError(f"expected an integer for {what}, got {word!r}")


def yesno(word, what):
    if word in ("yes", "no"):
        return word == "yes"
    raise MdgpuError(f"expected yes or no for {what}, got {word!r}")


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
