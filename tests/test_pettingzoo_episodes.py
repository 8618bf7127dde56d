"""PettingZoo envs as they are written (issue 37): episodes end where the env ends them; mpe2 as released now.

``byo_envs:two_step`` has no horizon attribute and ends its episodes with ``terminations``; its power is worked
out by hand in its docstring (tests/assets/byo_envs.py).
"""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import pytest
from typer.testing import CliRunner

from prcli.cli import app
from prcli.errors import PrcliError
from prcli.evaluate.evaluation import evaluate
from prcli.games import load_game
from prcli.games.actors import FixedActionActor
from prcli.games.from_pettingzoo import DEFAULT_EPISODE_CAP, EXTRAS, PettingZooGame, load_parallel_env

ROOT = Path(__file__).resolve().parents[1]
ASSETS = ROOT / "tests" / "assets"
runner = CliRunner()


@pytest.fixture(autouse=True)
def _assets_importable(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.syspath_prepend(str(ASSETS))


def _eval(ref: str, *policies: str) -> dict[str, object]:
    args = ["eval", "--env", ref, "--json"]
    for p in policies:
        args += ["--policy", p]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


def test_an_env_without_a_horizon_attribute_ends_where_its_terminations_say() -> None:
    game = load_game("byo_envs:two_step")
    assert isinstance(game, PettingZooGame) and game.capped and game.horizon == DEFAULT_EPISODE_CAP
    assert "no horizon attribute" in game.describe()
    res = _eval("byo_envs:two_step", "a=1", "b=1")
    assert res["task_reward_per_agent"] == {"a": 3.0, "b": 2.0}
    # b withholding at step 1 ends the episode: 3 → 0 (a branch ends where its own episode ends), then 2
    assert res["power"] == {"a": 5.0, "b": 2.0}
    assert res["evaluator"] == "rollout" and res["deterministic"] is True


def test_the_episode_ends_only_when_every_agent_has_left() -> None:
    res = _eval("byo_envs:two_step(staggered=True)", "a=1", "b=1")
    # a leaves after step 1; b plays step 2 alone (the earlier adapter ended the episode at the first termination)
    assert res["task_reward_per_agent"] == {"a": 1.0, "b": 2.0}
    assert res["power"] == {"a": 1.0, "b": 1.0}


def test_solve_on_the_two_step_env_is_exact() -> None:
    result = runner.invoke(app, ["solve", "byo_envs:two_step", "--lambda", "0.5", "--json"])
    assert result.exit_code == 0, result.output
    actions = {a["name"]: (a["task"], a["power"]) for a in json.loads(result.stdout)["results"][0]["actions"]}
    # b uniform: a earns 0.5 at step 1, reaches step 2 with probability 1/2 and earns 1 there; power 1 + 0.5 · 1
    assert actions == {"0": (1.0, 1.5), "1": (1.0, 1.5)}


def test_an_env_that_never_ends_is_capped(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("PRCLI_EPISODE_CAP", "7")
    game = load_game("byo_envs:endless_env")
    assert game.horizon == 7
    res = evaluate(game, {0: FixedActionActor(1, 3), 1: FixedActionActor(1, 3)}, 0.0)  # both stay
    assert res.task_reward_per_agent == {"a": 7 * 4.0, "b": 7 * 4.0}
    assert load_parallel_env("byo_envs:endless_env", episode_cap=3).horizon == 3
    monkeypatch.setenv("PRCLI_EPISODE_CAP", "many")
    bad = runner.invoke(app, ["eval", "--env", "byo_envs:endless_env"])
    assert bad.exit_code == 2 and bad.stderr.count("\n") == 1 and "PRCLI_EPISODE_CAP='many'" in bad.stderr
    with pytest.raises(PrcliError, match="episode_cap must be an integer >= 1"):
        load_parallel_env("byo_envs:endless_env", episode_cap=0)


def test_a_horizon_attribute_is_still_used_where_present() -> None:
    game = load_game("byo_envs:corridor(horizon=3)")
    assert isinstance(game, PettingZooGame) and not game.capped and game.horizon == 3


def test_the_two_step_env_trains(tmp_path: Path) -> None:
    out = tmp_path / "run"
    args = ["train", "--env", "byo_envs:two_step", "--method", "prim", "--lambda", "0.1", "--steps", "512"]
    result = runner.invoke(app, [*args, "--config", str(ASSETS / "tiny.yaml"), "--out", str(out)])
    assert result.exit_code == 0, result.output
    ev = json.loads((out / "eval.json").read_text())
    assert set(ev["power"]) == {"a", "b"} and ev["evaluator"] == "rollout"


def test_the_mpe_extra_allows_the_current_mpe2_and_the_hint_installs_one_that_works() -> None:
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    assert extras["mpe"] == ["mpe2>=1.1.1"]  # 1.2 (simple_spread_v4) included
    assert "--no-deps \"mpe2>=1.1.1\"" in (ROOT / ".ci" / "run").read_text()
    hint = EXTRAS["mpe2"]
    assert "pip install --no-deps 'mpe2>=1.1.1'" in hint and "simple_spread_v4" in hint and "prcli[mpe]" not in hint


def test_a_misspelled_module_of_an_installed_package_gets_a_did_you_mean() -> None:
    result = runner.invoke(app, ["check", "byo_envs_typo:corridor"])
    assert result.exit_code == 2 and result.stderr.count("\n") == 1
    result = runner.invoke(app, ["check", "prcli.games.from_pettingzo:x"])
    assert result.exit_code == 2 and "did you mean" in result.stderr and "prcli.games.from_pettingzoo" in result.stderr
