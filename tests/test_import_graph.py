"""The engine's import graph: no circle anywhere in mdgpu/, and the core never reaches the
LAMMPS layer, the CLI or validation (a static walk over every import statement, including
those inside functions)."""
import ast
import os

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PKG = os.path.join(ROOT, "mdgpu")

# Modules that must not import the LAMMPS layer, the command line or the validation tools.
CORE_PREFIXES = ("mdgpu.simulation", "mdgpu.state", "mdgpu.fixes", "mdgpu.fix", "mdgpu.backends",
                 "mdgpu.pair", "mdgpu.potentials", "mdgpu.thermo", "mdgpu.groups", "mdgpu.units",
                 "mdgpu.styles", "mdgpu.parse", "mdgpu.reporting", "mdgpu.textout", "mdgpu.errors",
                 "mdgpu.compute", "mdgpu.random_mars", "mdgpu.minimize")
FORBIDDEN_FOR_CORE = ("mdgpu.lammps", "mdgpu.cli", "mdgpu.validate", "mdgpu.bench", "mdgpu.interactive",
                      "validation")


def _modules():
    mods = {}
    for dirpath, _, files in os.walk(PKG):
        for f in files:
            if f.endswith(".py"):
                path = os.path.join(dirpath, f)
                rel = os.path.relpath(path, ROOT)[:-3].replace(os.sep, ".")
                name = rel[:-len(".__init__")] if rel.endswith(".__init__") else rel
                mods[name] = (path, f == "__init__.py")
    return mods


def _edges(mods):
    graph = {}
    for name, (path, is_pkg) in mods.items():
        tree = ast.parse(open(path).read(), path)
        package = name if is_pkg else name.rpartition(".")[0]
        out = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")
                    base = base[:len(base) - (node.level - 1)]
                    mod = ".".join(base + ([node.module] if node.module else []))
                else:
                    mod = node.module
                # `from pkg import sub` imports the submodule pkg.sub when there is one.
                targets = [f"{mod}.{a.name}" if f"{mod}.{a.name}" in mods else mod for a in node.names]
            else:
                continue
            out.update(t for t in targets if t in mods or t.startswith("validation"))
        out.discard(name)
        graph[name] = out
    return graph


def _cycles(graph):
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, comps = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in graph:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                comps.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return comps


def test_no_import_circle_in_mdgpu():
    assert _cycles(_edges(_modules())) == []


def test_core_does_not_import_the_lammps_layer():
    graph = _edges(_modules())
    bad = {m: sorted(t for t in ts if t.startswith(FORBIDDEN_FOR_CORE))
           for m, ts in graph.items() if m.startswith(CORE_PREFIXES)}
    assert {m: ts for m, ts in bad.items() if ts} == {}


def test_the_walk_sees_imports_inside_functions():
    """The walker would miss a lazy import if it only read module level: check it on a known one."""
    graph = _edges(_modules())
    assert "mdgpu.trajectory" in graph["mdgpu.simulation"]  # imported inside Simulation.keep
    with pytest.raises(AssertionError):
        assert _cycles({"a": {"b"}, "b": {"a"}}) == []
