"""The package's modules import one another one way, in the order the data flows (issue 16): no
module reaches, at import time or lazily inside a function, one that reaches it back. Imports under
``if TYPE_CHECKING:`` are annotations only and do not count."""

from __future__ import annotations

import ast
from pathlib import Path

import networkx as nx

PACKAGE = Path(__file__).resolve().parents[2] / "hisnet"


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _type_checking_blocks(tree: ast.AST) -> set[int]:
    """Ids of the import nodes inside ``if TYPE_CHECKING:`` blocks."""
    out: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and getattr(node.test, "id", getattr(node.test, "attr", None)) == "TYPE_CHECKING":
            out.update(id(n) for n in ast.walk(node) if isinstance(n, ast.ImportFrom | ast.Import))
    return out


def import_graph() -> nx.DiGraph:
    modules = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
    g = nx.DiGraph()
    g.add_nodes_from(modules)
    for name, path in modules.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        skip = _type_checking_blocks(tree)
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for node in ast.walk(tree):
            if id(node) in skip:
                continue
            targets = []
            if isinstance(node, ast.ImportFrom) and node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                stem = ".".join(base + ([node.module] if node.module else []))
                targets = [stem] if node.module else [f"{stem}.{a.name}" for a in node.names]
            elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("hisnet"):
                targets = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names if a.name.startswith("hisnet")]
            for t in targets:
                if t in modules and t != name and t != "hisnet":  # the package's face re-exports the stages
                    g.add_edge(name, t)
    g.remove_node("hisnet")
    return g


def test_the_graph_sees_the_imports():
    """The check can fail: it finds the edges it is meant to judge."""
    g = import_graph()
    assert g.has_edge("hisnet.run.solve", "hisnet.assembly.operating")  # a lazy import inside a function
    assert g.has_edge("hisnet.faces.cli", "hisnet.errors")
    assert g.has_edge("hisnet.input.loader", "hisnet.physics.components")


def test_no_module_imports_one_that_imports_it_back():
    cycles = sorted(nx.simple_cycles(import_graph()), key=len)
    assert not cycles, "import cycles: " + "; ".join(" -> ".join(c + c[:1]) for c in cycles[:10])
