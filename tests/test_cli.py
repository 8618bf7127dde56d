from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from prcli.cli import app

runner = CliRunner()


def test_solve_json_schema() -> None:
    result = runner.invoke(app, ["solve", "attack_defense", "--lambda", "0.25", "--lambda", "0.5", "--json"])
    assert result.exit_code == 0, result.output
    out = json.loads(result.stdout)
    assert set(out) >= {"game", "ego", "results", "thresholds", "pareto"}
    assert out["game"] == "attack_defense" and out["ego"] == "player_0"
    assert [r["best_action"] for r in out["results"]] == ["X", "Y"]
    x = next(a for a in out["results"][1]["actions"] if a["name"] == "X")
    assert x == {"name": "X", "task": 3.0, "power": 3.0, "objective": 1.5}
    assert out["thresholds"] == [pytest.approx(1 / 3)]


def test_solve_table_output() -> None:
    result = runner.invoke(app, ["solve", "larger_attack_defense", "-l", "0.3"])
    assert result.exit_code == 0, result.output
    assert "B ★" in result.output and "λ=0.2" in result.output


def test_games_and_check() -> None:
    assert runner.invoke(app, ["games"]).exit_code == 0
    result = runner.invoke(app, ["check", "coin_division"])
    assert result.exit_code == 0, result.output


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["solve", "nope", "-l", "0.1"], "unknown game 'nope'"),
        (["solve", "attack_defense", "-l", "-0.5"], "lambda must be a finite number >= 0, got -0.5"),
        (["solve", "attack_defense", "-l", "nan"], "lambda must be a finite number >= 0, got nan"),
        (["solve", "attack_defense", "-l", "0.1", "--ego", "bob"], "unknown agent 'bob'"),
        (["solve", "attack_defense", "-l", "0.1", "--aggregate", "median"], "unknown aggregate 'median'"),
        (["solve", "attack_defense", "-l", "0.1", "--gamma", "0"], "gamma must be in (0, 1]"),
    ],
)
def test_bad_input_is_one_line_exit_2(args: list[str], message: str) -> None:
    result = runner.invoke(app, args)
    assert result.exit_code == 2
    assert message in result.stderr
    assert "Traceback" not in result.output
    assert len(result.stderr.strip().splitlines()) == 1


def test_malformed_game_file_writes_nothing(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text('type = "matrix"\nactions = ["X"]\npayoffs = [[[1, "x"]]]\n')
    out = tmp_path / "figs"
    result = runner.invoke(app, ["plot", "payoffs", str(bad), "--out", str(out)])
    assert result.exit_code == 2
    assert "payoffs[0][0]" in result.stderr
    assert not out.exists()


def test_plot_payoffs_writes_pngs(tmp_path: Path) -> None:
    result = runner.invoke(app, ["plot", "payoffs", "larger_attack_defense", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    for name in ["larger_attack_defense_action_values.png", "larger_attack_defense_pareto.png"]:
        data = (tmp_path / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000
    assert not list(tmp_path.glob(".*"))  # no temporary files left behind
