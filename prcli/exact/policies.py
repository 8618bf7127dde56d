"""Exact (tabular) policies for the evaluators: action distributions per agent and state."""

from __future__ import annotations

from collections.abc import Hashable, Iterable, Mapping
from typing import Protocol

import numpy as np

from prcli.games.base import Game


class Policy(Protocol):
    """Any joint policy that gives each agent's action distribution in a state."""

    def probs(self, agent: int, state: Hashable) -> np.ndarray:
        """Probabilities over ``agent``'s actions in ``state`` (sums to 1)."""
        ...


class DefaultPolicy:
    """The on-policy behaviour written in the game file (uniform where the file says nothing)."""

    def __init__(self, game: Game) -> None:
        self.game = game

    def probs(self, agent: int, state: Hashable) -> np.ndarray:
        return self.game.default_policy_probs(agent, state)


class OverridePolicy:
    """``base`` everywhere except that ``agent`` plays ``action`` in ``states`` (all states if None)."""

    def __init__(self, base: Policy, agent: int, action: int, n_actions: int, states: Iterable[Hashable] | None = None) -> None:
        self.base, self.agent = base, agent
        self.states = None if states is None else frozenset(states)
        self._onehot = np.eye(n_actions)[action]

    def probs(self, agent: int, state: Hashable) -> np.ndarray:
        if agent == self.agent and (self.states is None or state in self.states):
            return self._onehot
        return self.base.probs(agent, state)


class TabularPolicy:
    """Explicit distributions ``table[(agent, state)]``, falling back to ``base`` elsewhere."""

    def __init__(self, table: Mapping[tuple[int, Hashable], np.ndarray], base: Policy) -> None:
        self.table, self.base = dict(table), base

    def probs(self, agent: int, state: Hashable) -> np.ndarray:
        got = self.table.get((agent, state))
        return got if got is not None else self.base.probs(agent, state)


def fixed_actions(game: Game, actions: Mapping[int, int], base: Policy | None = None) -> Policy:
    """Each agent in ``actions`` always plays its given action; the others follow ``base``."""
    policy: Policy = base if base is not None else DefaultPolicy(game)
    for agent, action in actions.items():
        policy = OverridePolicy(policy, agent, action, game.num_actions(agent))
    return policy
