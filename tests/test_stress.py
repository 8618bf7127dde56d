from __future__ import annotations

import itertools
import json
from collections.abc import Hashable
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tabular import TabularActor, deterministic_game
from typer.testing import CliRunner

from prcli.cli import app
from prcli.errors import PrcliError
from prcli.evaluate.evaluation import evaluate
from prcli.evaluate.stress import AdversarialFault, RunPolicies, k_step_power, load_fault_models, select_faults, stress_test
from prcli.games import Game, load_game
from prcli.games.actors import observe

runner = CliRunner()
ASSETS = Path(__file__).parent / "assets"
XX = ["--env", "attack_defense", "--policy", "player_0=X", "--policy", "player_1=X"]


def _random_actors(game: Game, seed: int) -> dict[int, TabularActor]:
    rng = np.random.default_rng(seed)
    return {
        i: TabularActor({(t, s): int(rng.integers(3)) for t in range(game.horizon) for s in range(3)}, 3)
        for i in range(game.num_agents)
    }


def _brute_force_power(game: Game, actors: dict[int, TabularActor], k: int) -> np.ndarray:
    """Σ_t mean_j [V_i(s_t) − min over all of j's k-sequences], each sequence rolled out on its own."""
    n = game.num_agents

    def ret(s: Hashable, t: int, j: int = 0, seq: tuple[int, ...] = ()) -> np.ndarray:
        total = np.zeros(n)
        while t < game.horizon and not game.is_terminal(s):
            a = [int(actors[i].probs([s], observe(game, [s], i))[0].argmax()) for i in range(n)]
            if seq:
                a[j], seq = seq[0], seq[1:]
            o = game.transition(s, tuple(a))[0]
            total, s, t = total + o.rewards, o.next_state, t + 1
        return total

    s, power = game.initial_distribution()[0][1], np.zeros(n)
    for t in range(game.horizon):
        for i in range(n):
            cops = [j for j in range(n) if j != i]
            worst = [min(ret(s, t, j, q)[i] for q in itertools.product(range(game.num_actions(j)), repeat=k)) for j in cops]
            power[i] += np.mean([ret(s, t)[i] - w for w in worst])
        a = tuple(int(actors[i].probs([s], observe(game, [s], i))[0].argmax()) for i in range(n))
        s = game.transition(s, a)[0].next_state
    return power


def _stress_json(args: list[str]) -> dict:  # type: ignore[type-arg]
    result = runner.invoke(app, ["stress", *args, "--json"])
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)  # type: ignore[no-any-return]


@pytest.mark.parametrize("action", ["X", "Y", "Z"])
def test_one_step_adversarial_drop_equals_solve_power(action: str) -> None:
    out = _stress_json(["--env", "attack_defense", "--policy", f"player_0={action}", "--policy", "player_1=X"]
                       + ["--fault", "adversarial", "--episodes", "20"])  # fmt: skip
    sol = json.loads(runner.invoke(app, ["solve", "attack_defense", "-l", "0", "--json"]).stdout)
    exact = next(a for a in sol["results"][0]["actions"] if a["name"] == action)
    ego = out["faults"][0]["egos"]["player_0"]
    assert ego["fault_free"]["mean"] == exact["task"]
    assert ego["drop"] == {"mean": exact["power"], "std": 0.0, "std_runs": 0.0, "min": exact["power"], "max": exact["power"]}
    assert ego["power"]["mean"] == ego["worst_drop"]["mean"] == exact["power"]  # 3 for X, 0 for Y
    assert out["engine"] == "shared"


@given(st.integers(0, 10_000), st.integers(2, 3), st.integers(1, 4))
@settings(max_examples=25, deadline=None)
def test_k1_power_equals_exact_power(seed: int, n_agents: int, horizon: int) -> None:
    game = deterministic_game(seed, n_agents, horizon)
    actors = _random_actors(game, seed + 1)
    exact = evaluate(game, actors, 0.0, method="exact")  # type: ignore[arg-type]
    assert k_step_power(game, actors, 1).tolist() == pytest.approx([exact.power[a] for a in game.agents], abs=1e-9)  # type: ignore[arg-type]


@pytest.mark.parametrize(("seed", "n_agents", "horizon"), [(0, 2, 3), (1, 3, 3), (2, 2, 4), (3, 3, 2)])
def test_k_step_power_brute_force_and_monotone(seed: int, n_agents: int, horizon: int) -> None:
    game = deterministic_game(seed, n_agents, horizon)
    actors = _random_actors(game, seed + 7)
    ks = list(range(1, horizon + 1))
    powers = [k_step_power(game, actors, k) for k in ks]  # type: ignore[arg-type]
    for k, p in zip(ks, powers, strict=True):
        assert p.tolist() == pytest.approx(_brute_force_power(game, actors, k).tolist(), abs=1e-9)
    faults = [(f"adv{k}", AdversarialFault(type="adversarial", k=k)) for k in ks]  # type: ignore[call-arg]
    res = stress_test(game, [RunPolicies("t", actors)], faults, episodes=8)  # type: ignore[arg-type]
    for i, a in enumerate(game.agents):
        power = [f.egos[a].power["mean"] for f in res.faults]  # type: ignore[index]
        worst = [f.egos[a].worst_over_times["mean"] for f in res.faults]  # type: ignore[index]
        assert power == pytest.approx([p[i] for p in powers], abs=1e-9)
        assert all(b >= a_ - 1e-9 for a_, b in itertools.pairwise(power))  # power_k non-decreasing in k
        assert all(b <= a_ + 1e-9 for a_, b in itertools.pairwise(worst))  # so the worst case is non-increasing


def test_one_batched_forward_per_agent_per_level() -> None:
    game = deterministic_game(5, 2, 4)
    actors = _random_actors(game, 6)
    faults = select_faults(load_fault_models(), ["adversarial_2", "random_half"])
    res = stress_test(game, [RunPolicies("t", actors)], faults, episodes=64)  # type: ignore[arg-type]
    assert [a.calls for a in actors.values()] == [4, 4] and res.cost["forwards"] == 8


@pytest.mark.parametrize("env", [XX, ["--env", "two_step_trust"]])
def test_random_fault_with_q0_is_fault_free(env: list[str]) -> None:
    for extra in [[], ["--stochastic"]]:
        out = _stress_json([*env, "--fault", "random", "--prob", "0", "--episodes", "30", *extra])
        for ego in out["faults"][0]["egos"].values():
            assert ego["faulted"] == ego["fault_free"] and ego["drop"]["max"] == ego["drop"]["min"] == 0.0
    assert out["engine"] == "sampled"


def test_sampled_engine_agrees_on_deterministic_policies() -> None:
    args = [*XX, "--fault", "adversarial", "--fault", "frozen", "--action", "Z", "--episodes", "10"]
    shared, sampled = _stress_json(args), _stress_json([*args, "--stochastic"])
    assert (shared["engine"], sampled["engine"]) == ("shared", "sampled")
    assert shared["faults"] == sampled["faults"]


STAY_GAME = """
type = "markov"
name = "relay"
players = ["a", "b"]
states = ["s"]
horizon = 4
[actions]
a = ["STAY", "GO"]
b = ["STAY", "GO"]
"""


def _stay_game(tmp_path: Path) -> Path:
    """Both players earn 1 per step in which both GO (horizon 4)."""
    text = STAY_GAME
    for x, y in itertools.product(["STAY", "GO"], repeat=2):
        r = 1 if x == y == "GO" else 0
        text += f'[[transition]]\nstate = "s"\nactions = ["{x}", "{y}"]\nnext = {{ s = 1.0 }}\nrewards = [{r}, {r}]\n'
    path = tmp_path / "relay.toml"
    path.write_text(text)
    return path


def test_frozen_at_stay(tmp_path: Path) -> None:
    game = ["--env", str(_stay_game(tmp_path)), "--policy", "a=GO", "--policy", "b=GO", "--episodes", "400"]
    ego = _stress_json([*game, "--fault", "frozen"])["faults"][0]["egos"]["a"]
    assert ego["fault_free"]["mean"] == 4.0
    assert ego["drop"]["mean"] == pytest.approx(2.5, abs=0.3)  # frozen from t0 ~ U{0..3}: the ego keeps t0
    assert (ego["drop"]["min"], ego["drop"]["max"]) == (1.0, 4.0)
    assert ego["worst_over_times"]["mean"] == 0.0 and ego["power"] is None
    same = _stress_json([*game, "--fault", "frozen", "--action", "GO", "--coplayer", "b"])["faults"][0]
    assert list(same["egos"]) == ["a"] and same["egos"]["a"]["drop"]["max"] == 0.0
    adv = _stress_json([*game, "--fault", "adversarial_3"])["faults"][0]["egos"]["b"]
    assert adv["drop"]["mean"] == pytest.approx(9 / 4, abs=0.3) and adv["power"]["mean"] == 9.0  # STAY for 3, 3, 2, 1 steps


def test_drawn_time_only_gives_the_same_drops_for_fewer_branches(tmp_path: Path) -> None:
    """Without the search over fault times the faulted returns and drops are the full run's, the worst case and power absent."""
    game = ["--env", str(_stay_game(tmp_path)), "--policy", "a=GO", "--policy", "b=GO", "--episodes", "200"]
    args = [*game, "--fault", "frozen", "--fault", "adversarial_2", "--fault", "random"]
    full, drawn = _stress_json(args), _stress_json([*args, "--drawn-time-only"])
    assert (full["search_times"], drawn["search_times"]) == (True, False)
    for f_full, f_drawn in zip(full["faults"], drawn["faults"], strict=True):
        for ego, e in f_drawn["egos"].items():
            for key in ("fault_free", "faulted", "drop"):
                assert e[key] == f_full["egos"][ego][key]
            assert e["worst_over_times"] is None and e["worst_drop"] is None and e["power"] is None
    game_, actors = deterministic_game(5, 2, 4), _random_actors(deterministic_game(5, 2, 4), 6)
    faults = select_faults(load_fault_models(), ["adversarial_2", "adversarial"])
    costs = [
        stress_test(game_, [RunPolicies("t", actors)], faults, episodes=16, deterministic=False, search_times=t).cost  # type: ignore[arg-type]
        for t in (True, False)
    ]
    assert costs[1]["nodes"] < costs[0]["nodes"] / 2


def test_deterministic_under_seed(tmp_path: Path) -> None:
    args = ["--env", "two_step_trust", "--fault", "random_half", "--fault", "adversarial_2", "--stochastic", "--episodes", "50"]
    a, b = _stress_json([*args, "--seed", "3"]), _stress_json([*args, "--seed", "3", "--out", str(tmp_path / "s.json")])
    assert a == b == json.loads((tmp_path / "s.json").read_text())
    assert _stress_json([*args, "--seed", "4"])["faults"] != a["faults"]


def test_out_never_silently_replaces_a_different_result(tmp_path: Path) -> None:
    out = tmp_path / "s.json"
    args = ["stress", "--env", "two_step_trust", "--fault", "random_half", "--stochastic", "--episodes", "20", "--out", str(out)]
    assert runner.invoke(app, [*args, "--seed", "3"]).exit_code == 0
    first = out.read_text()
    again = runner.invoke(app, [*args, "--seed", "3"])
    assert again.exit_code == 0 and f"unchanged {out}" in again.output.replace("\n", "")
    refused = runner.invoke(app, [*args, "--seed", "4"])
    assert refused.exit_code == 2 and "different content" in refused.output and "Traceback" not in refused.output
    assert out.read_text() == first
    assert runner.invoke(app, [*args, "--seed", "4", "--force"]).exit_code == 0 and out.read_text() != first


def test_fault_config_is_data(tmp_path: Path) -> None:
    cfg = tmp_path / "faults.yaml"
    cfg.write_text("faults:\n  frozen_z: {type: frozen, action: Z}\n  noisy: {type: random, prob: 1.0, coplayer: player_1}\n")
    out = _stress_json([*XX, "--faults-config", str(cfg), "--fault", "frozen_z", "--fault", "noisy"])
    frozen, noisy = out["faults"]
    assert frozen["params"] == {"type": "frozen", "action": "Z", "coplayer": None}
    assert frozen["egos"]["player_0"]["drop"]["mean"] == 3.0
    assert list(noisy["egos"]) == ["player_0"] and noisy["egos"]["player_0"]["drop"]["min"] in (0.0, 3.0)
    cfg.write_text("faults:\n  bad: {type: random, prob: 1.5}\n  worse: {type: teleport}\n  k0: {type: adversarial, k: 0}\n")
    with pytest.raises(PrcliError, match=r"faults\.bad\.random\.prob: Input should be less than or equal to 1") as e:
        load_fault_models(cfg)
    assert "faults.worse" in str(e.value) and "faults.k0.adversarial.k" in str(e.value)


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from prcli.train.config import load_config
    from prcli.train.runs import start_run

    run = tmp_path_factory.mktemp("stress") / "run"
    start_run(load_config(ASSETS / "tiny.yaml", {"method": "prim", "lambda": 0.5}), run, progress=False)
    return run


def test_trained_run_dirs(tiny_run: Path) -> None:
    from prcli.train.run_actors import load_adversaries

    xx = ["--policy", "player_0=X", "--policy", "player_1=X"]  # the trained agents play Y (no power): force X
    out = _stress_json([str(tiny_run), str(tiny_run), *xx, "--fault", "adversarial", "--fault", "learned", "--episodes", "10"])
    assert out["runs"] == [str(tiny_run)] * 2 and out["game"] == "attack_defense"
    ev = json.loads(runner.invoke(app, ["eval", str(tiny_run), *xx, "--json"]).stdout)
    game = load_game("attack_defense")
    adversaries = load_adversaries(tiny_run, game)
    assert set(adversaries) == {(0, 1), (1, 0)}
    adv, learned = out["faults"]
    for i, agent in enumerate(game.agents):
        assert adv["egos"][agent]["fault_free"]["mean"] == ev["task_reward_per_agent"][agent] == 3.0
        assert adv["egos"][agent]["power"]["mean"] == adv["egos"][agent]["drop"]["mean"] == ev["power"][agent] == 3.0
        assert adv["egos"][agent]["drop"]["std_runs"] == 0.0
        start = game.initial_distribution()[0][1]
        b = int(adversaries[(i, 1 - i)].probs([start], observe(game, [start], 1 - i))[0].argmax())
        joint = (0, b) if i == 0 else (b, 0)
        assert learned["egos"][agent]["drop"]["mean"] == 3.0 - game.transition(start, joint)[0].rewards[i]
    # the run's policies in another game: only one of the same shapes; --scripted is for --env alone
    for extra, message in [
        (["--env", "close_pot_far_pot"], "other agents, actions or observations"),
        (["--scripted", "x"], "--scripted"),
    ]:
        bad = runner.invoke(app, ["stress", str(tiny_run), "--fault", "random", *extra])
        assert bad.exit_code == 2 and message in bad.stderr


def test_runs_from_different_games(tmp_path: Path) -> None:
    for name in ["attack_defense", "larger_attack_defense"]:
        (tmp_path / name).mkdir()
        (tmp_path / name / "config.yaml").write_text(f"env: {name}\nlearners: []\n")
    result = runner.invoke(app, ["stress", str(tmp_path / "attack_defense"), str(tmp_path / "larger_attack_defense"),
                                 "--fault", "adversarial"])  # fmt: skip
    assert result.exit_code == 2 and "all runs must be on one game" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ([*XX, "--fault", "random", "--prob", "1.5"], "--prob must be in [0, 1], got 1.5"),
        ([*XX, "--fault", "random", "--prob", "-0.1"], "--prob must be in [0, 1], got -0.1"),
        ([*XX, "--fault", "adversarial", "--k", "0"], "--k must be >= 1, got 0"),
        ([*XX, "--fault", "adversarial", "--k", "2"], "k must be between 1 and the horizon of attack_defense (1), got 2"),
        ([*XX, "--fault", "frozen"], "has no action 'STAY' for player_0, player_1; expected one of ['X', 'Y', 'Z']"),
        ([*XX, "--fault", "frozen", "--action", "Q"], "has no action 'Q'"),
        ([*XX, "--fault", "adversarial", "--prob", "0.5"], "--prob does not apply to fault models ['adversarial']"),
        ([*XX, "--fault", "typo"], "unknown fault model 'typo'; expected one of ['adversarial',"),
        ([*XX, "--fault", "learned"], "has no learned adversary adversary_player_1_vs_player_0"),
        ([*XX, "--fault", "random", "--coplayer", "bob"], "unknown agent 'bob'"),
        ([*XX, "--fault", "random", "--episodes", "0"], "--episodes must be >= 1, got 0"),
        ([*XX], "give at least one --fault MODEL"),
        (["--fault", "random"], "give run directories, or --env GAME"),
        (["no/such/run", "--fault", "random"], "run directory 'no/such/run' does not exist"),
        ([*XX, "--fault", "random", "--faults-config", "nope.yaml"], "config 'nope.yaml' not found"),
    ],
)
def test_bad_input_is_one_line_exit_2(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, args: list[str], message: str) -> None:
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, ["stress", *args])
    assert result.exit_code == 2, result.output
    assert message in result.stderr
    assert "Traceback" not in result.output and len(result.stderr.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []
