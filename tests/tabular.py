"""Small deterministic Markov games and table-driven policies, shared by the tests of the evaluators."""

from __future__ import annotations

from collections.abc import Hashable, Sequence

import numpy as np

from prcli.games import MarkovGame, random_markov_game


class TabularActor:
    """A deterministic policy read from a table state -> action (unseen states: action 0); counts its calls."""

    def __init__(self, table: dict[Hashable, int], n: int) -> None:
        self.table, self.n, self.calls = table, n, 0

    def probs(self, states: Sequence[Hashable], obs: np.ndarray) -> np.ndarray:
        self.calls += 1
        return np.eye(self.n)[[self.table.get(s, 0) for s in states]]


def deterministic_game(seed: int, n_agents: int, horizon: int) -> MarkovGame:
    """A random Markov game (3 states, 3 actions, integer rewards) with each transition made its likeliest successor."""
    rng = np.random.default_rng(seed)
    g = random_markov_game(rng, n_agents=n_agents, n_states=3, n_actions=3, horizon=horizon, integer_rewards=True)
    P = np.zeros_like(g.P)
    np.put_along_axis(P, g.P.argmax(axis=-1)[..., None], 1.0, axis=-1)
    return MarkovGame("det", g.agents, [g.action_names(i) for i in range(n_agents)], g.states, P, g.R, g.initial, horizon)
