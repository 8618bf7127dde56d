"""The Python API (``prcli/api.py``): the README's ten lines run, and each job agrees with its command."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

import prcli.api as pr
from prcli.cli import app
from prcli.errors import PrcliError

ROOT = Path(__file__).resolve().parents[1]
ASSETS = ROOT / "tests" / "assets"


def readme_api_block() -> str:
    text = (ROOT / "README.md").read_text()
    section = text[text.index("## Python API") :]
    match = re.search(r"```python\n(.*?)```", section, re.DOTALL)
    assert match is not None, "README: no python block under '## Python API'"
    return match.group(1)


def test_the_readmes_ten_lines_run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    code = readme_api_block()
    assert len(code.strip().splitlines()) <= 10
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "README.md", "exec"), {})  # noqa: S102 - the README's own example
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "3.0 {'player_0': 3.0, 'player_1': 3.0}"  # X against X: the co-player's Z takes it all
    assert out[1] == "{'player_0': 0.0, 'player_1': 0.0} {'player_0': 'Y', 'player_1': 'Y'}"  # PRIM learns the safe Y


def test_evaluate_agrees_with_prcli_eval() -> None:
    res = pr.evaluate("attack_defense", {"player_0": "X", 1: 0}, lam=0.25)
    result = CliRunner().invoke(app, ["eval", "--env", "attack_defense", "--policy", "player_0=X", "--policy", "player_1=X",
                                      "--lambda", "0.25", "--json"])  # fmt: skip
    assert result.exit_code == 0, result.output
    assert res.to_json() == json.loads(result.stdout.strip().splitlines()[-1])


class _Predict:
    def predict(self, obs: np.ndarray, deterministic: bool = True) -> tuple[np.ndarray, None]:
        return np.array([2]), None


@pytest.mark.parametrize(
    ("spec", "row"),
    [
        ("Z", [0, 0, 1]),
        (1, [0, 1, 0]),
        ("random", [1 / 3] * 3),
        (None, [1, 0, 0]),  # the game file's on-policy behaviour: X
        ("default", [1, 0, 0]),
        (_Predict(), [0, 0, 1]),
        (lambda obs: 1, [0, 1, 0]),
    ],
)
def test_every_form_of_a_policy(spec: Any, row: list[float]) -> None:
    game = pr.load("attack_defense")
    actor = pr.policy(game, "player_1", spec)
    start = game.initial_distribution()[0][1]
    assert np.allclose(actor.probs([start], game.observation_batch([start], 1))[0], row)


def test_a_policy_prcli_cannot_read_is_one_clear_error() -> None:
    game = pr.load("attack_defense")
    with pytest.raises(PrcliError, match=r"policy for player_0: 3.5 is none of"):
        pr.policy(game, "player_0", 3.5)
    with pytest.raises(PrcliError, match=r"unknown action for player_0 'W'"):
        pr.policy(game, "player_0", "W")


def test_train_and_load_a_run_on_an_adapted_pettingzoo_env(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.syspath_prepend(str(ASSETS))
    run = pr.train("byo_envs:corridor", method="sbpr", lam=0.25, steps=256, config=ASSETS / "tiny.yaml", out=tmp_path / "r")
    assert run.config.env == "byo_envs:corridor" and run.config.method == "sbpr" and set(run.policies) == {0, 1}
    again = pr.evaluate(run.game, run.policies, lam=0.25)
    assert again.power == run.result["power"] and again.task_reward == run.result["task_reward"]
    assert pr.load_run(tmp_path / "r").result == run.result
