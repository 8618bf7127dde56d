"""configs/atlas.yaml (issue 21, point 3, not run yet): it loads, dry-runs, and uses the kitchen set-up at T = 400."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from prcli.cli import app
from prcli.experiments.sweep_spec import load_sweep
from prcli.train.kitchen_defaults import scaled_kitchen_config

ROOT = Path(__file__).resolve().parents[1]
LAYOUTS = ("cramped_room", "asymmetric_advantages", "coordination_ring", "forced_coordination", "counter_circuit_o_1order")


def test_the_atlas_grid_is_five_layouts_by_three_methods_by_three_seeds() -> None:
    sweep = load_sweep(ROOT / "configs" / "atlas.yaml")
    assert len(sweep.runs) == 5 * 3 * 3
    assert {run.config.env for run in sweep.runs} == {f"overcooked:{name}" for name in LAYOUTS}
    scaled = scaled_kitchen_config("overcooked:cramped_room", 400)  # what `prcli train` gives such a kitchen
    for run in sweep.runs:
        cfg = run.config
        assert (cfg.ppo.n_steps, cfg.ppo.batch_size) == (scaled["ppo"]["n_steps"], scaled["ppo"]["batch_size"])
        assert (cfg.agent_phase_steps, cfg.total_steps) == (scaled["agent_phase_steps"], scaled["total_steps"])
        assert cfg.shaping_anneal_steps == scaled["shaping_anneal_steps"]


def test_the_atlas_dry_run_lists_every_run_and_writes_nothing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(app, ["sweep", str(ROOT / "configs" / "atlas.yaml"), "--dry-run"])
    assert result.exit_code == 0, result.output
    assert sum(line.rstrip().endswith(": new") for line in result.output.splitlines()) == 45
    assert list(tmp_path.iterdir()) == []
