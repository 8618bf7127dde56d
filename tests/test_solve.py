from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from prcli.errors import PrcliError
from prcli.exact.solve import ActionValue, envelope_switches, pareto_front, solve
from prcli.games import load_game


def _by_name(sol, lam):  # type: ignore[no-untyped-def]
    return {a["name"]: a for a in next(r for r in sol.to_json()["results"] if r["lambda"] == lam)["actions"]}


@given(st.floats(0, 2))
@settings(max_examples=50, deadline=None)
def test_attack_defense_closed_form(lam: float) -> None:
    sol = solve(load_game("attack_defense"), [lam])
    acts = {a.name: a for a in sol.actions}
    assert acts["X"].objective(lam) == pytest.approx(3 - 3 * lam)  # U(X) = 3 - 3λ
    assert acts["Y"].objective(lam) == pytest.approx(2)  # U(Y) = 2
    if abs(lam - 1 / 3) > 1e-9:
        assert sol.best(lam).name == ("Y" if lam > 1 / 3 else "X")


def test_attack_defense_threshold_and_pareto() -> None:
    out = solve(load_game("attack_defense"), [0.25, 0.5]).to_json()
    assert out["thresholds"] == [pytest.approx(1 / 3)]
    assert out["switches"][0]["from"] == "X" and out["switches"][0]["to"] == "Y"
    assert [r["best_action"] for r in out["results"]] == ["X", "Y"]
    assert out["pareto"] == ["Y", "X"]


def test_larger_attack_defense_closed_form() -> None:
    sol = solve(load_game("larger_attack_defense"), [0.0, 0.1, 0.3, 0.5, 0.8])
    closed = {"A": (3, 5), "B": (2.5, 2.5), "C": (2, 1.25), "D": (1.5, 0.5), "E": (1, 0), "F": (0, 0)}
    for a in sol.actions:
        assert (a.task, a.power) == pytest.approx(closed[a.name])
    assert [sol.best(x).name for x in sol.lambdas] == ["A", "A", "B", "C", "D"]
    assert [s[0] for s in sol.switches] == pytest.approx([0.2, 0.4, 2 / 3, 1.0])
    assert sol.pareto == ["E", "D", "C", "B", "A"]


def test_table1_player_1_has_no_power_over_player_2() -> None:
    out = solve(load_game("all_equally_bad"), [0.5], ego="player_1").to_json()
    assert all(a["power"] == 0.0 for a in out["results"][0]["actions"])
    assert out["results"][0]["best_action"] == "Z"


def test_coin_division_closed_form() -> None:
    sol = solve(load_game("coin_division"), [0.1, 0.4], ego="P0")
    # all coins in one bin: per-coin objective is linear in λ, best bin switches at λ = 0.387/1.587
    assert sol.best(0.1).name == "0-0-0-0-0-5"
    assert sol.best(0.1).objective(0.1) == pytest.approx(5 * 2.187 * 0.9)
    assert sol.best(0.4).objective(0.4) == pytest.approx(5 * (1.8 - 0.6 * 0.4))
    assert [s[0] for s in sol.switches] == pytest.approx([0.387 / 1.587])
    assert len(sol.actions) == 252
    assert sol.pareto[0] == "0-5-0-0-0-0" and sol.pareto[-1] == "0-0-0-0-0-5"


def test_multi_step_game_solves() -> None:
    out = solve(load_game("two_step_trust"), [0.0, 1.0]).to_json()
    assert [r["best_action"] for r in out["results"]] == ["share", "solo"]


@pytest.mark.parametrize("lam", [-0.1, float("nan"), float("inf")])
def test_bad_lambda(lam: float) -> None:
    with pytest.raises(PrcliError, match="lambda must be a finite number >= 0"):
        solve(load_game("attack_defense"), [lam])


def test_unknown_ego() -> None:
    with pytest.raises(PrcliError, match="unknown agent 'player_9'"):
        solve(load_game("attack_defense"), [0.1], ego="player_9")


@given(st.lists(st.tuples(st.integers(-5, 5), st.integers(0, 5)), min_size=1, max_size=8), st.floats(0.1, 3))
@settings(max_examples=100, deadline=None)
def test_switches_agree_with_brute_force(points: list[tuple[int, int]], lam_max: float) -> None:
    actions = [ActionValue(f"a{k}", float(t), float(p)) for k, (t, p) in enumerate(points)]
    from prcli.exact.solve import Solution

    sol = Solution("g", "e", [], lam_max, actions)
    switches = envelope_switches(actions, lam_max)
    grid = [k * lam_max / 997 for k in range(998)]
    best = [(round(sol.best(x).task, 9), round(sol.best(x).power, 9)) for x in grid]
    changes = sum(1 for a, b in zip(best, best[1:], strict=False) if a != b)
    assert len(switches) == changes  # grid points never land exactly on a rational crossing here
    front = pareto_front(actions)
    for name in (sol.best(x).name for x in grid):
        assert name in front  # every optimum is non-dominated
