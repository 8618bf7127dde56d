"""A kitchen without a config of its own trains with Close-Pot-Far-Pot's set-up scaled to its horizon (issue 21, point 2)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from prcli.cli import app
from prcli.config_files import find_config
from prcli.io import read_yaml_mapping
from prcli.train.config import TrainConfig, load_config
from prcli.train.kitchen_defaults import kitchen_defaults, scaled_kitchen_config


def test_a_shipped_layout_gets_the_kitchen_set_up_scaled_to_horizon_400() -> None:
    data = kitchen_defaults("overcooked:cramped_room")
    assert data is not None
    cfg = load_config(None, data)
    base = load_config(find_config("close_pot_far_pot"))
    assert cfg.env == "overcooked:cramped_room"
    # one 400-step episode per env per PPO update, four per minibatch, the base's 8 updates and 18 iterations
    assert (cfg.ppo.n_steps, cfg.ppo.batch_size) == (400, 1600)
    assert cfg.agent_phase_steps == 8 * 16 * 400 and cfg.total_steps == 18 * cfg.agent_phase_steps
    assert cfg.shaping_anneal_steps == cfg.total_steps and cfg.iterations == base.iterations == 18
    # everything not counted in episodes is the base kitchen's
    for key in ("network", "n_envs", "shaping", "dr_prob", "adversary_phase_steps", "adversary_ppo", "lam", "eval_every"):
        assert getattr(cfg, key) == getattr(base, key), key
    assert cfg.ppo.learning_rate == base.ppo.learning_rate and cfg.ppo.ent_coef_final == base.ppo.ent_coef_final
    assert TrainConfig().network != cfg.network  # not the matrix-game defaults


def test_the_base_kitchen_scaled_to_its_own_horizon_is_its_config() -> None:
    data = read_yaml_mapping(find_config("close_pot_far_pot"), "config file")
    assert scaled_kitchen_config("close_pot_far_pot", 105) == data


def test_games_with_a_config_or_that_are_not_kitchens_keep_theirs() -> None:
    assert kitchen_defaults("close_pot_far_pot") is None  # configs/close_pot_far_pot.yaml
    assert kitchen_defaults("attack_defense") is None  # a matrix game: the built-in defaults


def _fake_start(calls: list[Any]) -> Any:
    def start_run(cfg: TrainConfig, run_dir: Path, progress: bool = True) -> dict[str, Any]:
        calls.append(cfg)
        return {}

    return start_run


def test_prcli_train_announces_the_set_up_and_the_packages_defaults(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    calls: list[TrainConfig] = []
    monkeypatch.setattr("prcli.train.runs.start_run", _fake_start(calls))
    layout = tmp_path / "tiny_kitchen.layout"
    layout.write_text(repr({"grid": "XXPXX\nO  2O\nX1  X\nXDXSX", "horizon": 50}))
    result = CliRunner().invoke(app, ["train", "--env", str(layout), "--method", "baseline", "--out", str(tmp_path / "run")])
    assert result.exit_code == 0, result.output
    lines = result.output.splitlines()
    assert "with the kitchen set-up of configs/close_pot_far_pot.yaml scaled to horizon 50" in lines[0]
    assert lines[1].startswith("tiny_kitchen: horizon 50; cook time 20*") and "the overcooked package's default" in lines[1]
    (cfg,) = calls
    assert (cfg.ppo.n_steps, cfg.ppo.batch_size, cfg.agent_phase_steps) == (50, 200, 6400)
    result = CliRunner().invoke(app, ["train", "--env", "overcooked:cramped_room", "--method", "prim", "--steps", "10",
                                      "--out", str(tmp_path / "run2")])  # fmt: skip
    assert result.exit_code == 0, result.output
    assert "horizon 400*; cook time 20*; orders onion×3 pays 20*" in result.output
    assert calls[-1].ppo.n_steps == 400 and calls[-1].iterations == 1
