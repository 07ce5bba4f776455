"""What fix setforce and aveforce share: their arguments ``fx fy fz [region ID]`` (NULL leaves
a component alone) with the refusals both give, and their global vector of three extensive
force components; both act during minimize too (LAMMPS's min_setup/min_post_force)."""
from __future__ import annotations

from .. import parse
from ..errors import MdgpuError
from ._force_args import components, refuse_region
from .base import Fix


def nullable_force(style, args):
    """[fx, fy, fz] of fix ``style`` (None for NULL; force units)."""
    usage = f"fix ID GROUP {style} fx fy fz [region ID]"
    parse.check_args(args, 3, usage)
    force = components(style, args, allow_null=True)
    k = 3
    while k < len(args):
        if args[k] == "region":
            if k + 2 > len(args):
                raise MdgpuError(f"missing value for keyword region (usage: {usage})")
            refuse_region(style, "region")
        raise MdgpuError(f"unknown keyword {args[k]} (usage: {usage})")
    return force


class NullableForceFix(Fix):
    """Base of the styles that act on the non-NULL force components ``force`` of a group."""
    in_minimize = True
    size_vector = 3
    extvector = True

    def __init__(self, fix_id, group, bit, force):
        super().__init__(fix_id, group, bit)
        self.force = list(force)

    @classmethod
    def from_args(cls, fix_id, group, bit, args):
        return cls(fix_id, group, bit, nullable_force(cls.style, args))
