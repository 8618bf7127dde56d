"""The README's layout table lists every module of the package, one short row each.

The modules are the ``.py`` files under ``prcli/`` as they are on disk, so a new, moved or renamed module
fails here until its row is written; a row naming a module that is gone fails too.
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "prcli"
#: the longest a module's row may be, in characters (one short line)
ROW_LIMIT = 150


def layout_section() -> str:
    """The README's ``## Layout`` section, up to the next ``## `` heading."""
    text = (ROOT / "README.md").read_text()
    found = re.search(r"^## Layout\n(.*?)(?=^## |\Z)", text, re.S | re.M)
    assert found, "README.md has no '## Layout' section"
    return found.group(1)


def module_rows() -> dict[str, str]:
    """Each table row whose first cell is a module's path (``prcli/....py``), by that path."""
    rows: dict[str, str] = {}
    for line in layout_section().splitlines():
        cell = re.match(r"\| `(prcli/[^`]*\.py)` \|", line)
        if cell:
            assert cell.group(1) not in rows, f"{cell.group(1)} has two rows in the layout table"
            rows[cell.group(1)] = line
    return rows


def modules() -> list[str]:
    """Every module file of the package, as a path from the repository root."""
    return sorted(p.relative_to(ROOT).as_posix() for p in PKG.rglob("*.py"))


def test_every_module_has_a_row_in_the_readme_layout_table() -> None:
    missing = [m for m in modules() if m not in module_rows()]
    assert not missing, "modules missing from README.md's layout table (add a row each):\n" + "\n".join(missing)


def test_the_layout_table_names_no_module_that_is_gone() -> None:
    gone = [m for m in module_rows() if not (ROOT / m).is_file()]
    assert not gone, "rows of README.md's layout table for modules that do not exist:\n" + "\n".join(gone)


def test_each_module_row_is_one_short_line() -> None:
    long = [f"{m} ({len(row)})" for m, row in module_rows().items() if len(row) > ROW_LIMIT]
    assert not long, f"layout table rows over {ROW_LIMIT} characters:\n" + "\n".join(long)


def test_the_check_sees_a_missing_module(tmp_path: Path) -> None:
    """The comparison above can fail: a module on disk without a row is reported."""
    (tmp_path / "prcli" / "games").mkdir(parents=True)
    (tmp_path / "prcli" / "games" / "new_game.py").write_text("")
    on_disk = sorted(p.relative_to(tmp_path).as_posix() for p in (tmp_path / "prcli").rglob("*.py"))
    assert [m for m in on_disk if m not in module_rows()] == ["prcli/games/new_game.py"]
