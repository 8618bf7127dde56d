"""The package's layering, checked on the source: lower layers never import higher ones, and no import cycles.

Layers, bottom to top: the base modules (errors, io, configs), ``games``, ``exact``, ``evaluate``,
``train``, ``report``, ``experiments``, ``api`` (``prcli/api.py``, the Python API), ``cli``. (Reports read run
directories; experiments compose runs and their reports, e.g. the demo writes figures; nothing in ``report``
needs ``experiments``.)
Every import counts, including those inside functions (a lazy import is still a dependency); for the
layers, ``if TYPE_CHECKING:`` blocks are exempt (annotations). Inside one layer's package they count too:
a lower module never needs a higher one, and a type needed only for annotations is no reason for an
import circle (a Protocol below both breaks it: ``games/overcooked/kitchen.py``, ``train/ego_context.py``).
"""

from __future__ import annotations

import ast
from pathlib import Path

PKG = Path(__file__).resolve().parents[1] / "prcli"
LAYERS = ["base", "games", "exact", "evaluate", "train", "report", "experiments", "api", "cli"]
BASE = {"prcli", "prcli.errors", "prcli.io", "prcli.config_files"}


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


def imports(path: Path, modules: set[str], *, annotations: bool = False) -> set[str]:
    """The prcli modules ``path`` imports at run time (resolved to modules, not names); with ``annotations``,
    those its ``if TYPE_CHECKING:`` blocks import too."""
    out: set[str] = set()

    def visit(node: ast.AST) -> None:
        for child in ast.iter_child_nodes(node):
            if _type_checking(child) and not annotations:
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


def graph(*, annotations: bool = False) -> dict[str, set[str]]:
    files = {module_name(p): p for p in PKG.rglob("*.py")}
    return {m: imports(p, set(files), annotations=annotations) - {m} for m, p in files.items()}


def find_cycle(edges: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of ``edges`` (``[a, b, ..., a]``), or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def dfs(m: str) -> list[str] | None:
        state[m] = 1
        stack.append(m)
        for d in sorted(edges.get(m, ())):
            if state.get(d) == 1:
                return [*stack[stack.index(d) :], d]
            if d not in state and (found := dfs(d)) is not None:
                return found
        stack.pop()
        state[m] = 2
        return None

    for m in sorted(edges):
        if m not in state and (found := dfs(m)) is not None:
            return found
    return None


def package(module: str) -> str:
    """The layer package a module belongs to (``prcli.train`` for ``prcli.train.methods.prim``; base: ``prcli``)."""
    return "prcli" if module in BASE else ".".join(module.split(".")[:2])


def test_every_module_is_in_a_layer_and_imports_only_its_own_or_lower_layers() -> None:
    bad = [
        f"{m} ({LAYERS[layer(m)]}) imports {d} ({LAYERS[layer(d)]})"
        for m, deps in graph().items()
        for d in sorted(deps)
        if layer(d) > layer(m)
    ]
    assert not bad, "imports that run back up the layers:\n" + "\n".join(bad)


def test_the_import_graph_has_no_cycles() -> None:
    # a package's __init__ importing its submodules is how a package exports, and it is an edge like any
    # other: importing the package runs them, so a submodule that imports the package back closes a circle
    cycle = find_cycle(graph())
    assert cycle is None, "import cycle: " + " -> ".join(cycle or [])


def test_no_import_cycle_inside_a_package_even_through_annotations() -> None:
    g = graph(annotations=True)
    inside = {m: {d for d in deps if package(d) == package(m)} for m, deps in g.items()}
    cycle = find_cycle(inside)
    assert cycle is None, "import cycle inside a package (annotation-only imports count): " + " -> ".join(cycle or [])


def test_the_cycle_check_sees_a_circle_made_of_annotations(tmp_path: Path) -> None:
    """The check above can fail: two modules of one package that need each other only for a type."""
    (tmp_path / "game.py").write_text("from prcli.games.overcooked import encoding\n")
    (tmp_path / "encoding.py").write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from prcli.games.overcooked.game import OvercookedGame\n"
    )
    mods = {"prcli.games.overcooked.game", "prcli.games.overcooked.encoding"}
    runtime = {f"prcli.games.overcooked.{n}": imports(tmp_path / f"{n}.py", mods) for n in ("game", "encoding")}
    typed = {f"prcli.games.overcooked.{n}": imports(tmp_path / f"{n}.py", mods, annotations=True) for n in ("game", "encoding")}
    assert find_cycle(runtime) is None
    enc, game = "prcli.games.overcooked.encoding", "prcli.games.overcooked.game"
    assert find_cycle(typed) == [enc, game, enc]
    assert package("prcli.train.methods.prim") == package("prcli.train.config") == "prcli.train"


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
