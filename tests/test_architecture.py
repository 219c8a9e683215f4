"""The import graph of ``tawex_pin``: no cycle, and no import from a lower stage to a higher one.

Every ``import``/``from ... import`` counts, lazy ones inside functions included (they create
the same coupling, only later). The stages, lowest first, are :data:`STAGES`; a module may import
from its own stage and from the stages before it.
"""

from __future__ import annotations

import ast
import functools
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "tawex_pin"

#: The data flow, lowest first (README, "Design").
STAGES: tuple[tuple[str, ...], ...] = (
    ("_version", "exceptions", "rotations", "checks", "fileio", "plotting", "progress",
     "references",
     "signals"),
    ("description",),
    ("model",),
    ("kinematics",),
    ("dynamics", "human"),
    ("simulation",),
    ("identification",),
    ("estimation",),
    ("control",),
    ("design",),
    ("viewer",),
    ("scenarios",),
    ("cli", "__main__", "bench"),
    ("__init__",),  # the public facade re-exports from below and is imported by nothing inside
)


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PKG.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _imports(path: Path) -> set[str]:
    """Absolute names of the tawex_pin modules ``path`` imports (lazy imports included)."""
    name = _module_name(path)
    pkg = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith("tawex_pin")}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg[:len(pkg) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            elif node.module and node.module.startswith("tawex_pin"):
                mod = node.module
            else:
                continue
            for a in node.names:  # `from pkg import module` imports the module
                sub = f"{mod}.{a.name}"
                out.add(sub if _exists(sub) else mod)
    out.discard(name)
    return out


def _exists(mod: str) -> bool:
    p = PKG.parent.joinpath(*mod.split("."))
    return p.with_suffix(".py").is_file() or (p / "__init__.py").is_file()


def _stage(mod: str) -> int:
    parts = mod.split(".")
    top = parts[1] if len(parts) > 1 else "__init__"
    for i, names in enumerate(STAGES):
        if top in names:
            return i
    raise AssertionError(f"{mod}: not in any stage of STAGES (add it)")


#: The modules, named at collection; their imports are parsed once, when a test first asks.
MODULES: tuple[str, ...] = tuple(sorted(_module_name(p) for p in PKG.rglob("*.py")))

# one worker parses the package (about 0.5 s of ast.parse) for all the tests below
pytestmark = pytest.mark.xdist_group("architecture")


@functools.cache
def graph() -> dict[str, set[str]]:
    """Module name -> the tawex_pin modules it imports."""
    return {_module_name(p): _imports(p) for p in sorted(PKG.rglob("*.py"))}


def test_every_module_has_a_stage() -> None:
    assert set(graph()) == set(MODULES)
    for mod in MODULES:
        _stage(mod)


@pytest.mark.parametrize("mod", MODULES)
def test_no_import_from_a_higher_stage(mod: str) -> None:
    up = sorted(m for m in graph()[mod] if _stage(m) > _stage(mod))
    assert not up, f"{mod} (stage {_stage(mod)}) imports from higher stages: {up}"


def test_no_import_cycle() -> None:
    """Depth-first search for a back edge in the module graph."""
    GRAPH = graph()
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> None:
        state[m] = 1
        stack.append(m)
        for n in sorted(GRAPH.get(m, ())):
            if n not in GRAPH:
                continue
            # a package importing its own submodules (re-exports) is not a cycle through them
            if n.startswith(m + ".") and m != "tawex_pin":
                continue
            if state.get(n) == 1:
                cyc = [*stack[stack.index(n):], n]
                raise AssertionError("import cycle: " + " -> ".join(cyc))
            if n not in state:
                visit(n)
        stack.pop()
        state[m] = 2

    for m in sorted(GRAPH):
        if m not in state:
            visit(m)


def test_the_graph_is_read() -> None:
    """The test can fail: the graph has the edges it must have."""
    assert "tawex_pin.kinematics.exo" in graph()["tawex_pin.kinematics.closure"]
    assert "tawex_pin.description.params" in graph()["tawex_pin.model"]
