"""The layers of rmp import in one direction only (docs/architecture.md).

Every ``import`` under ``src/rmp`` is read with ``ast`` — at module level, inside functions and
under ``TYPE_CHECKING`` alike — and checked against the layer order below: a module may import
its own layer and the layers beneath it, never one above. That also rules out every import
cycle between packages; cycles between the modules of one package are checked separately.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"

#: Lowest first. A module belongs to the first entry its dotted name starts with.
LAYERS = [
    (
        "rmp",
        "rmp.errors",
        "rmp.tolerances",
        "rmp._ompl",
        "rmp.signals",
        "rmp.filenames",
        "rmp.threads",
    ),
    ("rmp.planner_choice",),
    ("rmp.io",),
    ("rmp.resource",),
    ("rmp.product",),
    ("rmp.process",),
    ("rmp.job",),
    ("rmp.settings",),
    ("rmp.rmpspace",),
    ("rmp.planning",),
    ("rmp.motion",),
    ("rmp.krl",),
    ("rmp.verify",),
    ("rmp.output",),
    ("rmp.pipeline", "rmp.pipeline_passes", "rmp.pipeline_drawing"),
    ("rmp.batch",),
    ("rmp.console",),
    ("rmp.commands",),
    ("rmp.cli",),
]


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted((SRC / "rmp").rglob("*.py")):
        parts = list(path.relative_to(SRC).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


MODULES = _modules()


def layer_of(module: str) -> int:
    best, best_len = None, -1
    for i, names in enumerate(LAYERS):
        for name in names:
            if (module == name or module.startswith(name + ".")) and len(name) > best_len:
                best, best_len = i, len(name)
    assert best is not None, f"{module} is in no layer of LAYERS"
    return best


def imports_of(module: str) -> set[str]:
    """The rmp modules ``module`` imports anywhere in its file (packages count by __init__)."""
    path = MODULES[module]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            names = [base] + [f"{base}.{a.name}" for a in node.names]
        else:
            continue
        found.update(n for n in names if n in MODULES)
    found.discard(module)
    return found


def test_every_module_has_a_layer():
    for module in MODULES:
        layer_of(module)


@pytest.mark.parametrize("module", sorted(MODULES))
def test_imports_point_down_the_layers(module):
    mine = layer_of(module)
    up = sorted(m for m in imports_of(module) if layer_of(m) > mine)
    assert not up, f"{module} (layer {LAYERS[mine][0]}) imports higher layers: {up}"


def test_nothing_imports_the_cli():
    users = sorted(m for m in MODULES if "rmp.cli" in imports_of(m))
    assert users == []


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``graph`` (Tarjan's strongly connected components), or None."""
    index, low, stack, on, counter = {}, {}, [], set(), [0]
    found: list[list[str]] = []

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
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
                found.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found[0] if found else None


def test_no_import_cycles_between_modules():
    """A package's ``__init__`` re-exports its modules; an edge to one's own enclosing package
    (which Python has already started to import) is not a cycle."""
    graph = {}
    for module in MODULES:
        own = {module.rsplit(".", i)[0] for i in range(1, module.count(".") + 1)}
        graph[module] = {m for m in imports_of(module) if m not in own}
    assert _cycle(graph) is None


def test_the_cycle_finder_finds_cycles():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c"]
    assert _cycle({"a": {"b"}, "b": set()}) is None
