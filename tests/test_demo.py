"""The demo's kitchen part shows the paper's point (issue 14.9): scripted strategies' ground-truth power, a high-power step."""

from __future__ import annotations

from pathlib import Path

import pytest
from PIL import Image
from typer.testing import CliRunner

from prcli.cli import app

runner = CliRunner()


def test_demo_kitchen_part_compares_the_scripted_strategies(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import prcli.experiments.demo as demo
    import prcli.train.runs as runs

    monkeypatch.setattr(demo, "solve_small_games", lambda out, log: None)  # the small-game parts are tested elsewhere
    monkeypatch.setattr(demo, "train_small_game", lambda out, log: "| small game table |\n")

    def no_training(*args, **kwargs):  # type: ignore[no-untyped-def]
        raise AssertionError("the demo's kitchen part trains nothing (it was a 1-iteration smoke run)")

    monkeypatch.setattr(runs, "run_or_reuse", no_training)
    result = runner.invoke(app, ["demo", "--out", str(tmp_path)], env={"COLUMNS": "80"})
    assert result.exit_code == 0, result.output
    md = (tmp_path / "close_pot_far_pot_strategies.md").read_text()
    assert md in result.stdout  # the Markdown table unwrapped at 80 columns
    rows = {line.split("|")[1].strip(): line for line in md.splitlines()[2:]}
    assert list(rows) == ["assembly_line", "one_shared", "both_private"]
    cells = {s: [c.strip() for c in line.split("|")[2:5]] for s, line in rows.items()}
    assert cells["both_private"][1:] == ["0", "0"]  # no shared pot, no power
    assert max(float(x) for x in cells["one_shared"][1:]) > 0 and max(float(x) for x in cells["assembly_line"][1:]) > 0
    peak = tmp_path / "close_pot_far_pot_one_shared_peak_power_step.png"
    assert Image.open(peak).width >= 360
    assert (tmp_path / "render_close_pot_far_pot_one_shared" / "episode.gif").is_file()
    assert "highest-power step" in result.stdout
