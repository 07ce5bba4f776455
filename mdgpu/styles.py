"""Registries of pair styles, fixes and computes under their LAMMPS style names.

A style is one class in one module of ``mdgpu/pair``, ``mdgpu/fix`` or ``mdgpu/compute``,
decorated with ``@pair_style("NAME")`` (or ``fix_style`` / ``compute_style``). The packages
import all their modules on first use (:func:`load`), so adding a style is adding a file: no
other module of the engine names it.
"""
from __future__ import annotations

import importlib
import pkgutil

_PACKAGES = {"pair": "mdgpu.pair", "fix": "mdgpu.fix", "compute": "mdgpu.compute"}
_REGISTRY: dict[str, dict[str, type]] = {kind: {} for kind in _PACKAGES}
_LOADED: set[str] = set()


def _register(kind):
    def decorator_for(name):
        def register(cls):
            known = _REGISTRY[kind]
            if name in known and known[name] is not cls:
                raise RuntimeError(f"{kind} style {name} is registered twice ({known[name].__module__}, "
                                   f"{cls.__module__})")
            cls.style = name
            known[name] = cls
            return cls
        return register
    return decorator_for


pair_style = _register("pair")
fix_style = _register("fix")
compute_style = _register("compute")


def load(kind: str) -> dict[str, type]:
    """{LAMMPS style name: class} of one kind, importing every module of its package once."""
    if kind not in _LOADED:
        try:
            pkg = importlib.import_module(_PACKAGES[kind])
        except ModuleNotFoundError as exc:
            if exc.name != _PACKAGES[kind]:
                raise
            pkg = None
        if pkg is not None:
            for info in pkgutil.iter_modules(pkg.__path__):
                if not info.name.startswith("_"):
                    importlib.import_module(f"{pkg.__name__}.{info.name}")
        _LOADED.add(kind)
    return _REGISTRY[kind]


def lookup(kind: str, name: str):
    """The class registered as ``name``, or None."""
    return load(kind).get(name)
