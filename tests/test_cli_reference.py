"""``docs/cli.md``'s command reference is generated from the typer app and kept current (``--check`` in CI)."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from prcli.cli import reference

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "cli.md"


def test_the_committed_reference_is_current(capsys: pytest.CaptureFixture[str]) -> None:
    assert reference.main(["--check", "--path", str(DOC)]) == 0, capsys.readouterr().err
    assert reference.updated(DOC.read_text()) == DOC.read_text()


def test_every_command_of_the_app_is_in_it() -> None:
    text = DOC.read_text()
    generated = text[text.index(reference.START) : text.index(reference.END)]
    paths = reference.command_paths()
    assert {"prcli", "prcli train", "prcli eval", "prcli plot", "prcli plot curves"} <= set(paths)
    for path in paths:
        assert f"\n### {path}\n" in generated, path
        assert f"```text\n{path} [OPTIONS]" in generated, path
    assert generated.count("\n### ") == len(paths)
    assert "`--max-states` | int | `10000` |" in generated  # name, type, default, help


def test_the_rest_of_the_file_is_left_as_it_is() -> None:
    text = DOC.read_text()
    hand = text[: text.index(reference.START)]
    assert "## The contract" in hand and "| command |" in hand
    edited = hand + reference.START + "\nold\n" + reference.END + "\n"
    assert reference.updated(edited) == hand + reference.render()


def test_a_changed_help_text_makes_the_check_fail(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    copy = tmp_path / "cli.md"
    shutil.copy(DOC, copy)
    assert reference.main(["--check", "--path", str(copy)]) == 0
    text = copy.read_text()
    old = "Refuse a game with more reachable states"
    assert old in text
    copy.write_text(text.replace(old, "Refuse a game with many reachable states", 1))
    assert reference.main(["--check", "--path", str(copy)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(copy) in err[0] and "stale" in err[0]
    assert reference.main(["--path", str(copy)]) == 0  # writing makes it current again
    assert copy.read_text() == text
    assert reference.main(["--check", "--path", str(copy)]) == 0


def test_the_output_does_not_depend_on_the_terminal(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("COLUMNS", "40")
    monkeypatch.setenv("FORCE_COLOR", "1")
    narrow = reference.render()
    assert "\x1b" not in narrow
    monkeypatch.setenv("COLUMNS", "300")
    assert reference.render() == narrow


def test_a_help_text_changed_in_the_app_makes_the_check_fail(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import typer

    copy = tmp_path / "cli.md"
    shutil.copy(DOC, copy)
    built = typer.main.get_command

    def changed(app: typer.Typer) -> object:
        root = built(app)
        option = next(p for p in root.commands["solve"].params if p.name == "max_states")  # type: ignore[attr-defined]
        option.help = "A new help text."
        return root

    monkeypatch.setattr(typer.main, "get_command", changed)
    assert reference.main(["--check", "--path", str(copy)]) == 1
    assert f"{copy} is stale" in capsys.readouterr().err
    assert reference.main(["--path", str(copy)]) == 0
    assert "| A new help text. |" in copy.read_text()
