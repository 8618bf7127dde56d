from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tabular import TabularActor, deterministic_game

from prcli.evaluate.evaluation import evaluate
from prcli.evaluate.rollout import rollout_power
from prcli.games import load_game
from prcli.games.actors import Actor, FixedActionActor


@given(st.integers(0, 10_000), st.integers(2, 3), st.integers(1, 4), st.sampled_from(["mean", "max", "sum"]))
@settings(max_examples=40, deadline=None)
def test_rollout_ground_truth_equals_exact_dp(seed: int, n_agents: int, horizon: int, aggregate: str) -> None:
    game = deterministic_game(seed, n_agents, horizon)
    assert game.deterministic_transitions
    rng = np.random.default_rng(seed + 1)
    actors: dict[int, Actor] = {
        i: TabularActor({(t, s): int(rng.integers(3)) for t in range(horizon) for s in range(3)}, 3) for i in range(n_agents)
    }
    exact = evaluate(game, actors, 0.3, aggregate=aggregate, method="exact")  # type: ignore[arg-type]
    rolled = evaluate(game, actors, 0.3, aggregate=aggregate, method="rollout")  # type: ignore[arg-type]
    assert rolled.evaluator == "rollout" and exact.evaluator == "exact"
    for a in game.agents:
        assert rolled.power[a] == pytest.approx(exact.power[a], abs=1e-9)
        assert rolled.task_reward_per_agent[a] == pytest.approx(exact.task_reward_per_agent[a], abs=1e-9)
        assert rolled.pr_objective[a] == pytest.approx(exact.pr_objective[a], abs=1e-9)


def test_rollout_on_attack_defense_matches_closed_form() -> None:
    game = load_game("attack_defense")
    actors = {0: FixedActionActor(0, 3), 1: FixedActionActor(1, 3)}  # X against Y
    tasks, powers, _ = rollout_power(game, actors)
    assert tasks.tolist() == [3.0, 2.0]
    assert powers.tolist() == [3.0, 0.0]  # player_1 can take X's 3 (by Z); column Y pays player_1 2 whatever row


def test_stochastic_rollouts_estimate_exact_values() -> None:
    game = load_game("coin_division")
    from prcli.games.actors import GameDefaultActor

    actors: dict[int, Actor] = {i: GameDefaultActor(game, i) for i in (1, 2, 3)}
    actors[0] = FixedActionActor(game.action_index(0, "0-0-0-0-0-5"), 252)
    exact = evaluate(game, actors, 0.1, deterministic=False, method="exact")
    mc = evaluate(game, actors, 0.1, deterministic=False, method="rollout", episodes=400, seed=3)
    assert mc.task_reward_per_agent["P0"] == pytest.approx(exact.task_reward_per_agent["P0"], rel=0.1)


def test_stochastic_power_brackets_the_exact_power_of_stochastic_policies() -> None:
    """Plug-in (biased high) and cross-fitted (biased low) estimates bracket Def. 1's expectation."""
    from prcli.evaluate.stochastic import stochastic_power
    from prcli.games.actors import GameDefaultActor

    game = load_game("two_step_trust")
    actors: dict[int, Actor] = {i: GameDefaultActor(game, i) for i in range(game.num_agents)}
    exact = evaluate(game, actors, 0.0, deterministic=False, method="exact")
    est = stochastic_power(game, actors, episodes=300, samples=16, seed=1)
    for i, a in enumerate(game.agents):
        truth = exact.power[a]
        plug, cross = est.power_plugin[:, i].mean(), est.power_crossfit[:, i].mean()
        assert cross <= plug
        slack = 3 * est.power_plugin[:, i].std() / np.sqrt(est.episodes) + 1e-9
        assert cross - slack <= truth <= plug + slack, (a, cross, truth, plug)
        assert est.task[:, i].mean() == pytest.approx(
            exact.task_reward_per_agent[a], abs=4 * est.task[:, i].std() / np.sqrt(300) + 1e-9
        )


def test_stochastic_power_rejects_odd_samples() -> None:
    from prcli.errors import PrcliError
    from prcli.evaluate.stochastic import stochastic_power

    game = load_game("two_step_trust")
    with pytest.raises(PrcliError, match="even"):
        stochastic_power(game, {}, samples=3)
