"""Any PettingZoo ParallelEnv through the adapter (``--env module:factory``): API, snapshots, exact power, CLI.

The envs live in ``tests/assets/byo_envs.py``; ``mpe2``'s ``simple_spread_v4`` (``v3`` on mpe2 1.1) is tested where
it is installed (the optional ``mpe`` extra).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test
from typer.testing import CliRunner

from prcli.cli import app
from prcli.errors import PrcliError
from prcli.evaluate.evaluation import evaluate
from prcli.games import load_game
from prcli.games.actors import FixedActionActor
from prcli.games.checks import check_game
from prcli.games.from_pettingzoo import EnvState, PettingZooGame, state_copy
from prcli.games.refs import env_slug
from prcli.games.to_pettingzoo import GameParallelEnv

ASSETS = Path(__file__).resolve().parent / "assets"


@pytest.fixture(autouse=True)
def _assets_importable(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.syspath_prepend(str(ASSETS))


def test_the_adapter_passes_pettingzoos_parallel_api_test() -> None:
    for ref in ("byo_envs:corridor", "byo_envs:corridor(horizon=3)", "byo_envs:matrix_env", "byo_envs:own_state_env"):
        game = load_game(ref)
        assert isinstance(game, PettingZooGame) and game.name == ref
        parallel_api_test(GameParallelEnv(game), num_cycles=100)
        check_game(game)
    assert load_game("byo_envs:corridor(horizon=3)").horizon == 3
    assert load_game("byo_envs:own_state_env").snapshot_method == "the env's own snapshot()/restore()"  # type: ignore[attr-defined]


@pytest.mark.parametrize("ref", ["byo_envs:corridor", "byo_envs:own_state_env"])
def test_snapshot_restore_is_exact(ref: str) -> None:
    game = load_game(ref)
    assert isinstance(game, PettingZooGame)
    rng = np.random.default_rng(0)
    s = game.sample_initial(rng)
    for _ in range(3):
        s, _ = game.step(s, (2, 2))  # both walk right
    assert isinstance(s, EnvState)
    before = [game.observation(s, i).copy() for i in range(2)]
    joints = [tuple(int(a) for a in rng.integers(3, size=2)) for _ in range(3)]
    runs = []
    for _ in range(2):  # the same actions from the one snapshot, twice
        cur, trace = s, []
        for joint in joints:
            if game.is_terminal(cur):
                break
            cur, rewards = game.step(cur, joint)
            trace.append((rewards, [game.observation(cur, i).tobytes() for i in range(2)]))
        runs.append(trace)
    assert runs[0] == runs[1] and runs[0]
    assert all(np.array_equal(before[i], game.observation(s, i)) for i in range(2))  # the snapshot itself is untouched
    nxt, rewards = game.step(s, (0, 1))  # a walks left, b stays: a deterministic, hand-checked step
    assert game.observation(nxt, 0).tolist() == [2.0, 4.0] and rewards == (4.0, 2.0)


@pytest.mark.parametrize("name", ["attack_defense", "larger_attack_defense"])
def test_power_on_a_wrapped_matrix_game_equals_the_exact_solvers(name: str) -> None:
    exact_game = load_game(name)
    adapted = load_game(f"byo_envs:matrix_env(game={name!r})")
    assert adapted.agents == exact_game.agents and adapted.horizon == exact_game.horizon == 1
    for a0 in range(exact_game.num_actions(0)):
        for a1 in range(exact_game.num_actions(1)):
            actors = {0: FixedActionActor(a0, exact_game.num_actions(0)), 1: FixedActionActor(a1, exact_game.num_actions(1))}
            want = evaluate(exact_game, actors, 0.25, method="exact")
            got = evaluate(adapted, actors, 0.25)
            assert got.evaluator == "rollout" and want.evaluator == "exact"
            assert got.power == want.power and got.task_reward_per_agent == want.task_reward_per_agent, (a0, a1)


@pytest.mark.parametrize(
    ("ref", "match"),
    [
        ("byo_envs:global_rng_env", r"its snapshot does not restore: the same actions from one snapshot gave different"),
        ("byo_envs:uncopyable_env", r"cannot be snapshotted with a deep copy \(TypeError: cannot pickle '_thread.lock'"),
        ("byo_envs:continuous_env", r"^env 'byo_envs:continuous_env': a, b have continuous actions \(Box[^;]*; power [^;]*$"),
        ("byo_envs:aec_env", r"the factory returns an AEC env"),
        ("byo_envs:not_an_env", r"the factory returns a dict, not a pettingzoo.ParallelEnv"),
        ("no_such_module_xyz:env", r"module 'no_such_module_xyz' does not import"),
        ("byo_envs:missing", r"module 'byo_envs' has no callable 'missing'"),
        ("byo_envs:corridor(horizon=open('x'))", r"argument horizon=open\('x'\) is not a literal"),
        ("byo_envs:corridor(3)", r"give the factory's arguments by keyword"),
        ("byo_envs:corridor(hrzn=3)", r"corridor\(...\) raised TypeError"),
    ],
)
def test_what_the_adapter_cannot_serve_is_one_clear_line_exit_2(
    ref: str, match: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    with pytest.raises(PrcliError, match=match):
        load_game(ref)
    monkeypatch.chdir(tmp_path)
    runner = CliRunner()
    for args in (["check", ref], ["eval", "--env", ref], ["train", "--env", ref, "--method", "baseline", "--steps", "64"]):
        result = runner.invoke(app, args)
        assert result.exit_code == 2, (args, result.output)
        lines = result.output.strip().splitlines()
        assert len(lines) == 1 and "Traceback" not in result.output and lines[0].startswith("error:"), result.output
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_train_eval_and_stress_on_an_adapted_env(tmp_path: Path) -> None:
    runner = CliRunner()
    runs = {}
    for method in ("baseline", "sbpr", "prim"):
        out = tmp_path / method
        result = runner.invoke(app, ["train", "--env", "byo_envs:corridor", "--method", method, "--lambda", "0.25",
                                     "--steps", "256", "--config", str(ASSETS / "tiny.yaml"), "--out", str(out),
                                     "--no-progress"])  # fmt: skip
        assert result.exit_code == 0, result.output
        runs[method] = out
        ev = json.loads((out / "eval.json").read_text())
        assert ev["evaluator"] == "rollout" and set(ev["power"]) == {"a", "b"}
    result = runner.invoke(app, ["eval", str(runs["prim"]), "--json"])
    assert result.exit_code == 0, result.output
    assert json.loads(result.output.strip().splitlines()[-1])["evaluator"] == "rollout"
    result = runner.invoke(app, ["stress", str(runs["prim"]), "--fault", "random", "--fault", "adversarial",
                                 "--episodes", "4", "--json"])  # fmt: skip
    assert result.exit_code == 0, result.output


def test_state_copy_keeps_the_state_of_envs_that_pickle_by_constructor_arguments() -> None:
    from gymnasium.utils.ezpickle import EzPickle

    class Counter(EzPickle):
        def __init__(self) -> None:
            EzPickle.__init__(self)
            self.n = 0

    c = Counter()
    c.n = 7
    assert __import__("copy").deepcopy(c).n == 0  # deepcopy rebuilds it from its constructor: the state is lost
    assert state_copy(c).n == 7 and state_copy({"inner": [c]})["inner"][0].n == 7


def test_run_names_are_file_name_safe() -> None:
    assert env_slug("mpe2.simple_spread_v3:parallel_env") == "mpe2.simple_spread_v3-parallel_env"
    assert env_slug("byo_envs:corridor(horizon=3)") == "byo_envs-corridor-horizon-3"
    assert env_slug("overcooked:cramped_room") == "overcooked-cramped_room"
    assert env_slug("envs/attack_defense.toml") == "attack_defense"


def test_mpe2_simple_spread() -> None:
    pytest.importorskip("mpe2")
    import importlib.util

    # mpe2 1.2 renamed simple_spread_v3 to v4 (issue 37): the name that exists in the installed release
    name = "simple_spread_v4" if importlib.util.find_spec("mpe2.simple_spread_v4") else "simple_spread_v3"
    game = load_game(f"mpe2.{name}:parallel_env")
    assert isinstance(game, PettingZooGame)
    assert (game.horizon, game.num_agents, game.num_actions(0), game.observation_shape(0)) == (25, 3, 5, (18,))
    parallel_api_test(GameParallelEnv(game), num_cycles=30)
    s = game.sample_initial(np.random.default_rng(1))
    a, ra = game.step(s, (1, 2, 3))
    b, rb = game.step(s, (1, 2, 3))
    assert ra == rb and all(np.array_equal(game.observation(a, i), game.observation(b, i)) for i in range(3))
    c, _ = game.step(s, (0, 0, 0))
    assert not np.array_equal(game.observation(a, 0), game.observation(c, 0))  # actions matter: the copy is live
    res = evaluate(game, {i: FixedActionActor(0, 5) for i in range(3)}, 0.25)
    assert res.evaluator == "rollout" and all(p >= 0 for p in res.power.values())
