"""The three force components of fix setforce, addforce and aveforce: a number, NULL (where
the style allows it: the component is left alone) or a LAMMPS variable ``v_name``, which mdgpu
does not model (it has no variables)."""
from __future__ import annotations

from .. import parse
from ..errors import MdgpuError, NotSupportedError

AXES = "xyz"


def components(style, args, allow_null):
    """[fx, fy, fz] from the first three words: floats, or None for NULL (force units)."""
    out = []
    for axis, word in zip(AXES, args[:3]):
        if word.startswith("v_"):
            raise NotSupportedError(f"fix {style} with a variable force ({word}) is not supported by mdgpu")
        if word == "NULL":
            if not allow_null:
                raise MdgpuError(f"fix {style} takes a number for f{axis}, not NULL")
            out.append(None)
        else:
            out.append(parse.finite(word, f"f{axis}"))
    return out


def refuse_region(style, key):
    """``region``: atoms move in and out of a region during a run, so it needs a per-atom
    region test on the backend, which mdgpu does not have."""
    raise NotSupportedError(f"fix {style} keyword {key} is not supported by mdgpu")
