"""The house's layers (docs/architecture.md): every import of the package, at module level or inside a function, goes
to a layer the importing one may use, and no module imports one that imports it back (no circle)."""

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "axonbeading"

#: What each part of the package may import (besides itself).  The analytic layer knows nothing of the finite elements;
#: the continuation engine knows no physics; plotting draws (it reads no run folder and computes no physics); the
#: workflows orchestrate; the command line is on top.
ALLOWED = {
    "parameters": set(),
    "io": set(),
    "constitutive": set(),
    "model": {"parameters"},
    "basestate": {"model", "parameters", "constitutive"},
    "damage": {"model", "parameters"},
    "stretch": {"model", "parameters", "constitutive"},
    "paper": {"model"},
    "linear": {"model", "parameters", "constitutive", "basestate", "damage", "swelling"},
    "swelling": {"model", "parameters", "constitutive", "basestate"},
    "continuation": {"io"},
    "fem": {"model", "parameters", "constitutive", "basestate", "damage", "linear", "continuation", "io"},
    "units": {"model", "parameters", "linear"},
    "runfolder": {"continuation", "io", "parameters"},
    "plotting": {"parameters", "io"},
    "workflows": {"parameters", "io", "constitutive", "model", "basestate", "damage", "stretch", "swelling", "paper", "linear",
                  "continuation", "fem", "units", "runfolder", "plotting"},
    "cli": {"parameters", "io", "model", "paper", "damage", "linear", "fem", "units", "workflows", "__init__"},
    "__init__": {"model", "linear"},
}


def _module_name(path: Path) -> str:
    rel = path.relative_to(SRC.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _part(module: str) -> str:
    parts = module.split(".")
    return "__init__" if len(parts) == 1 else parts[1]


def _exists(module: str) -> bool:
    base = SRC.parent.joinpath(*module.split("."))
    return base.with_suffix(".py").exists() or (base / "__init__.py").exists()


def _imports(path: Path) -> set:
    """The package modules ``path`` imports (anywhere in it), resolved to files: ``from X import y`` is ``X.y`` when
    that is a module, else ``X``."""
    me = _module_name(path)
    package = me if path.name == "__init__.py" else me.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            elif node.module and node.module.startswith("axonbeading"):
                target = node.module
            else:
                continue
            for alias in node.names:
                out.add(f"{target}.{alias.name}" if _exists(f"{target}.{alias.name}") else target)
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith("axonbeading")}
    return {m for m in out if _exists(m) and m != me}


MODULES = {_module_name(p): p for p in sorted(SRC.rglob("*.py"))}
GRAPH = {name: _imports(path) for name, path in MODULES.items()}


@pytest.mark.parametrize("name", sorted(MODULES))
def test_imports_go_down_the_layers(name):
    mine = _part(name)
    assert mine in ALLOWED, f"{name}: a part of the package without a place in the layers (add it to ALLOWED and docs)"
    wrong = sorted(m for m in GRAPH[name] if _part(m) != mine and _part(m) not in ALLOWED[mine])
    assert not wrong, f"{name} imports {', '.join(wrong)}: above its layer"


def test_no_circle():
    """Depth-first search for a cycle among the modules (package ``__init__`` files included)."""
    state, path = {}, []

    def visit(node):
        state[node] = "open"
        path.append(node)
        for nxt in sorted(GRAPH.get(node, ())):
            if state.get(nxt) == "open":
                raise AssertionError("import circle: " + " -> ".join(path[path.index(nxt):] + [nxt]))
            if nxt not in state:
                visit(nxt)
        path.pop()
        state[node] = "done"

    for node in sorted(GRAPH):
        if node not in state:
            visit(node)
