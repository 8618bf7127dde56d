"""The kitchen engine switch: ``kitchen_engine`` in the config, ``--kitchen-engine`` on ``prcli eval``, the fallback."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from prcli.cli import app
from prcli.errors import PrcliError
from prcli.games import load_game
from prcli.games.overcooked import FastKitchenEngine, OvercookedGame
from prcli.games.overcooked import game as game_module
from prcli.train.config import load_config

runner = CliRunner()
EVAL = ["eval", "--env", "close_pot_far_pot", "--scripted", "assembly_line", "--json"]


@pytest.mark.parametrize(
    ("strategy", "soups", "power"),
    [("assembly_line", 7, (160.0, 1140.0)), ("one_shared", 9, (0.0, 1180.0)), ("both_private", 8, (0.0, 0.0))],
)
def test_eval_gives_the_same_json_on_both_engines(strategy: str, soups: int, power: tuple[float, float]) -> None:
    outputs = {}
    for engine in ("fast", "simulator"):
        result = runner.invoke(app, [*EVAL[:4], strategy, "--json", "--kitchen-engine", engine])
        assert result.exit_code == 0, result.output
        outputs[engine] = result.stdout
    assert outputs["fast"] == outputs["simulator"]
    res = json.loads(outputs["fast"])
    assert res["task_reward"] == 20.0 * soups
    assert res["power"] == {"player_0": power[0], "player_1": power[1]}


def test_unknown_engine_is_one_line_exit_2() -> None:
    result = runner.invoke(app, [*EVAL, "--kitchen-engine", "turbo"])
    assert result.exit_code == 2
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and "'turbo'" in lines[0] and "fast" in lines[0] and "simulator" in lines[0]


def test_config_default_and_old_configs(tmp_path: Path) -> None:
    assert load_config().kitchen_engine == "fast"
    old = tmp_path / "config.yaml"  # a run config written before the key existed
    old.write_text("env: close_pot_far_pot\nmethod: baseline\n")
    assert load_config(old).kitchen_engine == "fast"
    assert load_config(old, {"kitchen_engine": "simulator"}).kitchen_engine == "simulator"
    with pytest.raises(PrcliError, match="kitchen_engine"):
        load_config(old, {"kitchen_engine": "turbo"})


def test_load_game_applies_the_engine() -> None:
    game = load_game("close_pot_far_pot")
    assert isinstance(game, OvercookedGame) and game.engine == "fast"
    assert load_game("close_pot_far_pot", kitchen_engine="simulator").engine == "simulator"
    assert load_game("attack_defense", kitchen_engine="simulator").name == "attack_defense"  # other games ignore it
    with pytest.raises(PrcliError, match="unknown kitchen engine 'turbo'"):
        load_game("attack_defense", kitchen_engine="turbo")


def test_refused_layout_falls_back_with_one_notice(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setattr(game_module, "_announced", set())
    monkeypatch.setattr(FastKitchenEngine, "supports", staticmethod(lambda game: "chefs that can collide"))
    first = load_game("close_pot_far_pot")
    second = load_game("close_pot_far_pot", kitchen_engine="fast")
    assert first.engine == second.engine == "simulator"
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "close_pot_far_pot" in err[0] and "chefs that can collide" in err[0] and "simulator" in err[0]


def test_step_batch_is_the_step_per_row() -> None:
    import numpy as np

    for engine in ("fast", "simulator"):
        game = load_game("explosion", kitchen_engine=engine)
        rng = np.random.default_rng(0)
        states = [game.random_state(rng) for _ in range(64)]
        joint = rng.integers(0, 6, size=(64, 2))
        nxt, rew = game.step_batch(states, joint, rng)
        for s, j, n, r in zip(states, joint, nxt, rew, strict=True):
            ref = game._simulate(s, tuple(int(a) for a in j))
            assert n == ref.next_state and list(r) == [ref.reward, ref.reward]
