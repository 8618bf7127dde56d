"""Batched action distributions (actors) and batched values (value functions) over a game's states.

An :class:`Actor` maps a batch of states (and the acting agent's observations of them) to action
probabilities in ONE call — for an SB3 model that is one forward pass for the whole vector of envs,
which is what keeps training close to SB3's own speed (per-env ``model.predict`` is ~3× slower).
A :class:`ValueFn` does the same for continuation values ``V_i(s)`` (a critic, a task-value net,
rollouts, or exact values in tests).
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from typing import Any, Protocol

import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3.common.base_class import BaseAlgorithm

from prcli.games.base import Game


class Actor(Protocol):
    """Action probabilities for a batch: ``probs(states, obs) -> (n, n_actions)``."""

    def probs(self, states: Sequence[Hashable], obs: np.ndarray) -> np.ndarray:
        """Rows are distributions over the agent's actions, one per state in the batch."""
        ...


class ModelActor:
    """The policy of an SB3 on-policy model (PPO), queried with one batched forward."""

    def __init__(self, model: BaseAlgorithm) -> None:
        self.model = model
        self._device = model.policy.device
        self._categorical = isinstance(model.action_space, spaces.Discrete)

    def probs(self, states: Sequence[Hashable], obs: np.ndarray) -> np.ndarray:
        policy = self.model.policy
        with torch.no_grad():
            tensor = torch.as_tensor(obs, device=self._device)
            if self._categorical:  # softmax of the action logits: half the cost of building a Distribution
                features = policy.extract_features(tensor, policy.pi_features_extractor)  # type: ignore[operator,arg-type]
                logits = policy.action_net(policy.mlp_extractor.forward_actor(features))  # type: ignore[operator,union-attr]
                return torch.softmax(logits, dim=-1).cpu().numpy()  # type: ignore[no-any-return]
            dist = policy.get_distribution(tensor)  # type: ignore[operator]
            return dist.distribution.probs.cpu().numpy()  # type: ignore[no-any-return,union-attr]


class GameDefaultActor:
    """The game file's on-policy behaviour for one agent (e.g. the coin game's 90% accepters).

    It is part of the game, not a learned policy, so evaluation never determinises it.
    """

    keep_stochastic = True

    def __init__(self, game: Game, agent: int) -> None:
        self.game, self.agent = game, agent

    def probs(self, states: Sequence[Hashable], obs: np.ndarray) -> np.ndarray:
        return np.stack([self.game.default_policy_probs(self.agent, s) for s in states])


class UniformActor:
    """Every action with equal probability (a random co-player; the benchmarks' zero-knowledge policy)."""

    keep_stochastic = True

    def __init__(self, n_actions: int) -> None:
        self.n_actions = n_actions

    def probs(self, states: Sequence[Hashable], obs: np.ndarray) -> np.ndarray:
        return np.full((len(states), self.n_actions), 1.0 / self.n_actions)


class FixedActionActor:
    """Always the same action (a scripted co-player, or Table 5's "interact oracle" adversary)."""

    def __init__(self, action: int, n_actions: int) -> None:
        self.row = np.eye(n_actions)[action]

    def probs(self, states: Sequence[Hashable], obs: np.ndarray) -> np.ndarray:
        return np.broadcast_to(self.row, (len(states), len(self.row)))


def is_determinised(actor: Actor, deterministic: bool) -> bool:
    """Whether evaluation plays ``actor``'s argmax: learned policies yes, the game's own behaviour never."""
    return deterministic and not getattr(actor, "keep_stochastic", False)


def sample_actions(probs: np.ndarray, rng: np.random.Generator, deterministic: bool = False) -> np.ndarray:
    """One action per row of ``probs``: argmax when ``deterministic``, else a vectorised draw."""
    if deterministic:
        return probs.argmax(axis=1)
    cdf = np.cumsum(probs, axis=1)
    u = rng.random((len(probs), 1)) * cdf[:, -1:]
    return np.minimum((u > cdf).sum(axis=1), probs.shape[1] - 1)


def observe(game: Game, states: Sequence[Hashable], agent: int) -> np.ndarray:
    """Stack ``agent``'s observations of ``states`` into one ``(n, *obs_shape)`` float32 array."""
    if not states:
        return np.zeros((0, *game.observation_shape(agent)), dtype=np.float32)
    return game.observation_batch(states, agent)


class ValueFn(Protocol):
    """Batched ``V_ego(s)``; terminal states are worth 0."""

    def values(self, states: Sequence[Hashable]) -> np.ndarray:
        """One value per state, in a single batched computation."""
        ...


class ActorRef:
    """An actor looked up by key at call time, so envs built early see models created later."""

    def __init__(self, table: Mapping[Any, Actor], key: Any) -> None:
        self.table, self.key = table, key

    def probs(self, states: Sequence[Hashable], obs: np.ndarray) -> np.ndarray:
        return self.table[self.key].probs(states, obs)
