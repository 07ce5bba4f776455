"""Object attributes <-> JSON plus named arrays, without pickles.

Encodable: None, bool, int, float, str, lists, tuples, dicts, numpy arrays and scalars (as
arrays, so every bit survives), and backend :class:`~mdgpu.backends.base.Values` (their host
copy). JSON forms: arrays ``{"__array__": NAME}``, Values ``{"__values__": NAME}``, tuples
``{"__tuple__": [...]}``, dicts ``{"__dict__": [[key, value], ...]}`` (keys of any encodable
kind). Anything else (open files, references to computes) is :class:`Unencodable`.
"""
from __future__ import annotations

import math

import numpy as np

from ..backends.base import Values


class Unencodable(Exception):
    """An attribute whose value a restart file cannot hold (the message names its type)."""


class Encoder:
    def __init__(self, arrays: dict, prefix: str):
        self.arrays, self.prefix, self.count = arrays, prefix, 0

    def _store(self, arr):
        name = f"{self.prefix}{self.count}"
        self.count += 1
        self.arrays[name] = np.array(arr, copy=True)
        return name

    def __call__(self, value):
        if value is None or isinstance(value, (bool, str)):
            return value
        if isinstance(value, int) and not isinstance(value, bool):
            return value
        if isinstance(value, float):
            # JSON keeps a finite float exactly (repr round trip); inf and nan go as arrays.
            return value if math.isfinite(value) else {"__array__": self._store(np.float64(value))}
        if isinstance(value, Values):
            return {"__values__": self._store(value.values())}
        if isinstance(value, (np.ndarray, np.generic)):
            if np.asarray(value).dtype == object:
                raise Unencodable("object array")
            return {"__array__": self._store(value), "scalar": isinstance(value, np.generic)}
        if isinstance(value, tuple):
            return {"__tuple__": [self(v) for v in value]}
        if isinstance(value, list):
            return [self(v) for v in value]
        if isinstance(value, dict):
            return {"__dict__": [[self(k), self(v)] for k, v in value.items()]}
        raise Unencodable(type(value).__name__)


def decode(obj, arrays: dict):
    """The value :class:`Encoder` encoded (Values come back as host Values)."""
    if isinstance(obj, list):
        return [decode(v, arrays) for v in obj]
    if not isinstance(obj, dict):
        return obj
    if "__array__" in obj:
        arr = arrays[obj["__array__"]]
        if "scalar" not in obj:  # a non-finite Python float
            return float(arr)
        return arr[()] if obj["scalar"] else arr.copy()
    if "__values__" in obj:
        return Values(arrays[obj["__values__"]].copy())
    if "__tuple__" in obj:
        return tuple(decode(v, arrays) for v in obj["__tuple__"])
    if "__dict__" in obj:
        return {_key(decode(k, arrays)): decode(v, arrays) for k, v in obj["__dict__"]}
    raise ValueError(f"unknown encoded value {sorted(obj)}")


def _key(k):
    return tuple(k) if isinstance(k, list) else k


def encode_attributes(obj, arrays: dict, prefix: str) -> dict:
    """{attribute: encoded value} of ``vars(obj)``; raises Unencodable naming the attribute."""
    enc = Encoder(arrays, prefix)
    out = {}
    for name, value in vars(obj).items():
        try:
            out[name] = enc(value)
        except Unencodable as exc:
            raise Unencodable(f"attribute {name} ({exc})") from None
    return out


def decode_attributes(encoded: dict, arrays: dict) -> dict:
    return {name: decode(v, arrays) for name, v in encoded.items()}
