"""The package's layering, checked on the source: lower layers never import higher ones, and no import cycles.

Layers, bottom to top: the base modules (errors, io, configs), ``games``, ``exact``, ``evaluate``,
``train``, ``report``, ``experiments``, ``cli``. (Reports read run directories; experiments compose runs
and their reports, e.g. the demo writes figures; nothing in ``report`` needs ``experiments``.)
Every import counts, including those inside functions (a lazy import is still a dependency); only
``if TYPE_CHECKING:`` blocks are exempt (annotations).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "prcli"
LAYERS = ["base", "games", "exact", "evaluate", "train", "report", "experiments", "cli"]
BASE = {"prcli", "prcli.errors", "prcli.io", "prcli.configs"}


def module_name(path: Path) -> str:
    parts = path.relative_to(PKG.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def layer(module: str) -> int:
    if module in BASE:
        return 0
    top = module.split(".")[1]
    assert top in LAYERS, f"{module}: not in a layer; add its package to LAYERS or its module to BASE"
    return LAYERS.index(top)


def _type_checking(node: ast.AST) -> bool:
    return isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)


def imports(path: Path, modules: set[str]) -> set[str]:
    """The prcli modules ``path`` imports at run time (resolved to modules, not names)."""
    out: set[str] = set()

    def visit(node: ast.AST) -> None:
        for child in ast.iter_child_nodes(node):
            if _type_checking(child):
                continue
            if isinstance(child, ast.Import):
                out.update(a.name for a in child.names if a.name.startswith("prcli"))
            elif isinstance(child, ast.ImportFrom) and child.module and child.module.startswith("prcli"):
                for a in child.names:
                    sub = f"{child.module}.{a.name}"
                    out.add(sub if sub in modules else child.module)
            visit(child)

    visit(ast.parse(path.read_text()))
    return out


def graph() -> dict[str, set[str]]:
    files = {module_name(p): p for p in PKG.rglob("*.py")}
    return {m: imports(p, set(files)) - {m} for m, p in files.items()}


def test_every_module_is_in_a_layer_and_imports_only_its_own_or_lower_layers() -> None:
    bad = [
        f"{m} ({LAYERS[layer(m)]}) imports {d} ({LAYERS[layer(d)]})"
        for m, deps in graph().items()
        for d in sorted(deps)
        if layer(d) > layer(m)
    ]
    assert not bad, "imports that run back up the layers:\n" + "\n".join(bad)


def test_the_import_graph_has_no_cycles() -> None:
    g = graph()
    # a package's __init__ importing its own submodules is how a package exports; the cycle check is on
    # the rest (a submodule importing its package's __init__ back would still be caught below)
    edges = {m: {d for d in deps if not d.startswith(m + ".")} for m, deps in g.items()}
    state: dict[str, int] = {}
    stack: list[str] = []

    def dfs(m: str) -> None:
        state[m] = 1
        stack.append(m)
        for d in sorted(edges.get(m, ())):
            if state.get(d) == 1:
                pytest.fail("import cycle: " + " -> ".join([*stack[stack.index(d) :], d]))
            if d not in state:
                dfs(d)
        stack.pop()
        state[m] = 2

    for m in sorted(edges):
        if m not in state:
            dfs(m)


def test_the_checker_sees_lazy_imports_and_skips_type_checking_blocks(tmp_path: Path) -> None:
    src = tmp_path / "mod.py"
    src.write_text(
        "from typing import TYPE_CHECKING\n"
        "if TYPE_CHECKING:\n    from prcli.cli import app\n"
        "def f():\n    from prcli.train import trainer\n    import prcli.report.tables\n"
    )
    found = imports(src, {"prcli.train.trainer", "prcli.report.tables"})
    assert found == {"prcli.train.trainer", "prcli.report.tables"}
    assert layer("prcli.train.trainer") > layer("prcli.games.base")  # such an import from games would be flagged
