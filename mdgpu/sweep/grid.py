"""The runs of a sweep: ``-var`` value lists, their combinations, and the key of each run."""
from __future__ import annotations

import hashlib
import itertools
import json

import numpy as np

from ..errors import MdgpuError


def parse_values(spec) -> list[str]:
    """Values of one sweep variable: ``a:b:n`` (n evenly spaced, both ends included),
    ``v1,v2,...``, one value, or a list of any of these (concatenated). Strings, as -var."""
    if isinstance(spec, (list, tuple)):
        return [v for s in spec for v in parse_values(s)]
    if not isinstance(spec, str):
        return [f"{spec:.10g}" if isinstance(spec, float) else str(spec)]
    text = spec.strip()
    if not text:
        raise MdgpuError("empty sweep value list")
    if text.count(":") not in (0, 2):
        raise MdgpuError(f"sweep range {text!r} is not a:b:n")
    if text.count(":") == 2:
        a, b, n = text.split(":")
        try:
            lo, hi, count = float(a), float(b), int(n)
        except ValueError:
            raise MdgpuError(f"sweep range {text!r} is not a:b:n (numbers, n an integer)") from None
        if count < 1:
            raise MdgpuError(f"sweep range {text!r} needs n >= 1")
        if count == 1 and lo != hi:
            raise MdgpuError(f"sweep range {text!r} with n = 1 needs a = b")
        # %.10g: 0.7:1.3:7 gives 0.7 0.8 ... 1.3, not 0.7999999999999999
        return [f"{v:.10g}" for v in np.linspace(lo, hi, count)]
    values = [v.strip() for v in text.split(",")]
    if any(not v for v in values):
        raise MdgpuError(f"sweep value list {text!r} has an empty entry")
    return values


def combinations(variables: dict) -> list[dict]:
    """Every combination of the variables' values (the first variable varies slowest)."""
    names = list(variables)
    lists = [parse_values(variables[n]) for n in names]
    for n in names:
        if not n or not n.replace("_", "a").isalnum():
            raise MdgpuError(f"invalid sweep variable name {n!r}")
    return [dict(zip(names, combo)) for combo in itertools.product(*lists)]


def run_key(input_text: str, variables: dict, backend: str) -> str:
    """sha1 of the script text, the run's variables and the backend: a rerun with the same
    three finds the finished result under this key and does not run it again."""
    blob = json.dumps({"input": input_text, "variables": {k: str(v) for k, v in sorted(variables.items())},
                       "backend": backend}, sort_keys=True)
    return hashlib.sha1(blob.encode()).hexdigest()
