from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from prcli.cli import app

runner = CliRunner()


def _stress(tmp_path: Path, name: str, action: str, extra: list[str]) -> Path:
    out = tmp_path / name
    args = [
        "stress",
        "--env",
        "attack_defense",
        "--policy",
        f"player_0={action}",
        "--policy",
        "player_1=X",
        "--episodes",
        "20",
        "--out",
        str(out),
        "--json",
        *extra,
    ]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    return out


def test_stress_table_and_figure(tmp_path: Path) -> None:
    files = [
        _stress(tmp_path, f"attack_defense__{a}__q{q}.json", a, ["--fault", "random", "--prob", str(q), "--fault", "adversarial"])
        for a in ("X", "Y")
        for q in (0.0, 0.5)
    ]
    table = tmp_path / "t.md"
    result = runner.invoke(app, ["stress-table", *map(str, files[::2]), "--out", str(table)])
    assert result.exit_code == 0, result.output
    text = table.read_text()
    rows = {line.split(" | ")[0] + " | " + line.split(" | ")[1]: line for line in text.splitlines() if line.startswith("| ")}
    x, y = rows["| X__q0.0 | player_0"], rows["| Y__q0.0 | player_0"]
    assert x.split(" | ")[2] == "3 ± 0" and y.split(" | ")[2] == "2 ± 0"
    assert x.endswith("k=1: 3 |") and y.endswith("k=1: 0 |")  # X carries 3 power, Y none (prcli solve's answer)
    for line in (x, y):  # mean drop = the mean of the row's per-fault drops (the numbers in parentheses)
        cells = line.strip("| ").split(" | ")
        drops = [float(c.split("(")[1].split(")")[0]) for c in cells[3:-2]]
        assert float(cells[-2]) == pytest.approx(sum(drops) / len(drops), rel=1e-2)
    ranked = runner.invoke(app, ["stress-table", *map(str, files), "--out", str(tmp_path / "t3.md")])
    assert ranked.exit_code == 0, ranked.output
    t3 = (tmp_path / "t3.md").read_text()
    assert "Spearman ρ = " in t3 and "over 8 (policy, ego) pairs" in t3
    bars = tmp_path / "bars.png"
    result = runner.invoke(app, ["stress-table", *map(str, files[::2]), "--out", str(tmp_path / "t2.md"), "--figure", str(bars)])
    assert result.exit_code == 0, result.output
    assert bars.read_bytes()[:4] == b"\x89PNG" and f"--figure {bars}" in (tmp_path / "t2.md").read_text()
    png = tmp_path / "f.png"
    result = runner.invoke(app, ["plot", "stress", *map(str, files), "--out", str(png)])
    assert result.exit_code == 0, result.output
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_stress_table_rejects_other_files_and_mixed_games(tmp_path: Path) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"x": 1}))
    result = runner.invoke(app, ["stress-table", str(bad), "--out", str(tmp_path / "t.md")])
    assert result.exit_code == 2 and "not a `prcli stress --out` result" in result.stderr
    a = _stress(tmp_path, "attack_defense__X.json", "X", ["--fault", "adversarial"])
    other = json.loads(a.read_text()) | {"game": "larger_attack_defense"}
    b = tmp_path / "other__X.json"
    b.write_text(json.dumps(other))
    result = runner.invoke(app, ["stress-table", str(a), str(b), "--out", str(tmp_path / "t.md")])
    assert result.exit_code == 2 and "different games" in result.stderr
    assert not (tmp_path / "t.md").exists()
