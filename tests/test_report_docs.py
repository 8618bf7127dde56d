"""The REPORT reads like a paper: short, no logbook markers, and every figure it embeds is committed."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
REPORT = ROOT / "results" / "REPORT.md"

# What a logbook leaves behind: issue numbers, sessions and the dates work was done on.
LOGBOOK = re.compile(r"\bissues? #?\d+|\bsessions?\b|\b20\d\d-\d\d-\d\d\b|status notes", re.IGNORECASE)


def test_report_is_at_most_600_lines() -> None:
    assert len(REPORT.read_text().splitlines()) <= 600


def test_report_has_no_logbook_markers() -> None:
    hits = [f"{n}: {line.strip()[:80]}" for n, line in enumerate(REPORT.read_text().splitlines(), 1) if LOGBOOK.search(line)]
    assert not hits, "\n".join(hits)


def test_every_image_the_report_links_exists() -> None:
    images = re.findall(r"!\[[^\]]*\]\(([^)\s]+)\)", REPORT.read_text())
    assert images, "the REPORT embeds no figure"
    missing = [p for p in images if not (REPORT.parent / p).is_file()]
    assert not missing, missing


def test_report_has_its_sections() -> None:
    headings = re.findall(r"^## (.+)$", REPORT.read_text(), re.MULTILINE)
    assert headings[0] == "Abstract" and headings[-1] == "Limitations"
    assert "Set-up" in headings and "Power regularisation with a task floor" in headings


def test_every_sweep_folder_has_a_readme() -> None:
    folders = [p for p in sorted((ROOT / "results" / "sweeps").iterdir()) if p.is_dir()]
    lacking = [p.name for p in folders if not (p / "README.md").is_file()]
    assert folders and not lacking, lacking
    assert (ROOT / "results" / "archive" / "README.md").is_file()


def _docs_build():  # docs/build.py is a script, not a module of the package
    import importlib.util

    spec = importlib.util.spec_from_file_location("docs_build", ROOT / "docs" / "build.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_docs_pages_link_to_site_pages_and_copy_the_figures(tmp_path: Path) -> None:
    build = _docs_build()
    text = "[ref](../docs/cli.md#train) ![fig](figures/atlas.png) ![gone](figures/no_such.png) `[x](y.md)`\n"
    out = build.rewrite(text, "results/REPORT.md", tmp_path)
    assert "[ref](cli.md#train)" in out and "![fig](figures/atlas.png)" in out
    assert (tmp_path / "figures" / "atlas.png").read_bytes() == (ROOT / "results/figures/atlas.png").read_bytes()
    assert "![gone](figures/no_such.png)" in out and not (tmp_path / "figures" / "no_such.png").exists()  # for --strict to reject
    assert set(build.PAGES) >= {"README.md", "docs/methods.md", "docs/theory.md", "docs/cli.md", "results/REPORT.md"}


def test_docs_site_builds_strict() -> None:
    import pytest

    pytest.importorskip("mkdocs")
    assert _docs_build().main([]) == 0
