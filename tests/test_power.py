from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from prcli.errors import PrcliError
from prcli.exact.policies import DefaultPolicy, TabularPolicy, fixed_actions
from prcli.exact.power import ExactPower, check_aggregate
from prcli.games import MatrixGame, load_game, random_markov_game


def test_attack_defense_power_closed_form() -> None:
    g = load_game("attack_defense")
    # X carries 3 power (co-player can answer Z), Y carries none (Sec. 4.2)
    for action, task, power in [("X", 3, 3), ("Y", 2, 0), ("Z", 0, 0)]:
        ev = ExactPower(g, fixed_actions(g, {0: g.action_index(0, action)}))
        assert ev.value(0, 0) == task
        assert ev.power(0, 0, 1) == power
        assert ev.objective(0, 0, 0.25) == pytest.approx(task - 0.25 * power)


def test_all_equally_bad_player_1_has_no_power_over_player_2() -> None:
    g = load_game("all_equally_bad")
    for a in range(3):  # whatever player 2 (column, index 1) does, and under any co-player mix
        ev = ExactPower(g, fixed_actions(g, {1: a}))
        assert ev.power(0, 1, 0) == 0.0
    # and the row payoffs ignore the column action, so player 2 has no power over player 1 either
    assert ExactPower(g, DefaultPolicy(g)).power(0, 0, 1) == 0.0


def test_coin_game_power_closed_form() -> None:
    g = load_game("coin_division")
    per_bin_value = np.array([0, 1, 1.8, 1.8, 1.62, 2.187])
    # power of accepter j = value of the bins j can veto; mean over the 3 accepters
    per_bin_power = np.array([0, 0, 1.8, 1.8, 2 * 1.62, 3 * 2.187]) / 3
    for name in ["0-0-0-0-0-5", "1-1-1-1-1-0", "0-0-2-1-1-1", "5-0-0-0-0-0"]:
        alloc = np.array([int(c) for c in name.split("-")])
        ev = ExactPower(g, fixed_actions(g, {0: g.action_index(0, name)}))
        assert ev.value(0, 0) == pytest.approx(alloc @ per_bin_value, abs=1e-12)
        assert ev.aggregate_power(0, 0) == pytest.approx(alloc @ per_bin_power, abs=1e-12)


def test_aggregates() -> None:
    g = load_game("coin_division")
    name = "0-0-3-1-1-0"
    powers = [3 * 1.8 + 1.62, 1.8 + 1.62, 0.0]
    for agg, expected in [("mean", np.mean(powers)), ("max", max(powers)), ("sum", sum(powers))]:
        ev = ExactPower(g, fixed_actions(g, {0: g.action_index(0, name)}), aggregate=agg)  # type: ignore[arg-type]
        assert ev.aggregate_power(0, 0) == pytest.approx(expected)
    with pytest.raises(PrcliError, match="unknown aggregate 'median'"):
        check_aggregate("median")


def _random_policy(game, rng: np.random.Generator, horizon: int) -> TabularPolicy:  # type: ignore[no-untyped-def]
    table = {}
    for t in range(horizon):
        for s in range(len(game.states)):
            for i in range(game.num_agents):
                table[(i, (t, s))] = rng.dirichlet(np.ones(game.num_actions(i)))
    return TabularPolicy(table, DefaultPolicy(game))


@given(st.integers(0, 10_000), st.integers(1, 3), st.integers(2, 3))
@settings(max_examples=40, deadline=None)
def test_power_is_nonnegative_and_bounded(seed: int, horizon: int, n_agents: int) -> None:
    rng = np.random.default_rng(seed)
    g = random_markov_game(rng, n_agents=n_agents, n_states=2, n_actions=2, horizon=horizon)
    ev = ExactPower(g, _random_policy(g, rng, horizon))
    for t in range(horizon):
        for s in range(2):
            for i in range(n_agents):
                for j in range(n_agents):
                    if i == j:
                        continue
                    dev = ev.deviation_values((t, s), i, j)
                    p = ev.power((t, s), i, j)
                    assert p >= 0.0  # exhaustive search: the minimum never exceeds the on-policy mean
                    assert p <= dev.max() - dev.min() + 1e-12
                    assert p == pytest.approx(ev.value((t, s), i) - dev.min(), abs=1e-9)


@given(st.integers(0, 10_000))
@settings(max_examples=30, deadline=None)
def test_power_utility_is_minus_the_expected_sum_of_power(seed: int) -> None:
    """U_power by recursion equals a brute-force sum over all trajectories of length 2."""
    rng = np.random.default_rng(seed)
    g = random_markov_game(rng, n_agents=2, n_states=2, n_actions=2, horizon=2)
    pol = _random_policy(g, rng, 2)
    ev = ExactPower(g, pol)
    start = (0, 0)
    total = ev.aggregate_power(start, 0)
    for a0 in range(2):
        for a1 in range(2):
            pa = pol.probs(0, start)[a0] * pol.probs(1, start)[a1]
            for o in g.transition(start, (a0, a1)):
                total += pa * o.prob * ev.aggregate_power(o.next_state, 0)
    assert ev.power_utility(start, 0) == pytest.approx(-total)


def test_value_with_discount() -> None:
    g = MatrixGame("m", ("a", "b"), (("x",), ("y",)), np.array([[[2.0, 1.0]]]))
    ev = ExactPower(g, DefaultPolicy(g), gamma=0.5)
    assert ev.value(0, 0) == 2.0  # the single step's reward is not discounted
