"""A PettingZoo ``ParallelEnv`` view of any :class:`~prcli.games.base.Game`."""

from __future__ import annotations

from collections.abc import Hashable
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from prcli.games.base import Game


class GameParallelEnv(ParallelEnv[str, np.ndarray, int]):
    """Play a :class:`Game` through the PettingZoo parallel API.

    The current simulator state is ``self.state``; because game transitions are pure, a snapshot is
    ``s = env.state`` and a restore is ``env.restore(s)``. Episodes end by termination when the
    game reaches a terminal state, or by truncation after ``game.horizon`` steps.
    """

    metadata = {"render_modes": [], "name": "prcli_game_v1", "is_parallelizable": True}

    def __init__(self, game: Game) -> None:
        self.game = game
        self.horizon = game.horizon  # the episode length, where other tools look for it (e.g. prcli's own adapter)
        self.possible_agents = list(game.agents)
        self.agents: list[str] = []
        self._obs_spaces = {
            a: spaces.Box(-np.inf, np.inf, shape=game.observation_shape(i), dtype=np.float32) for i, a in enumerate(game.agents)
        }
        self._act_spaces = {a: spaces.Discrete(game.num_actions(i)) for i, a in enumerate(game.agents)}
        self.state: Hashable = None
        self.t = 0
        self._rng = np.random.default_rng()

    def observation_space(self, agent: str) -> spaces.Space[Any]:
        return self._obs_spaces[agent]

    def action_space(self, agent: str) -> spaces.Space[Any]:
        return self._act_spaces[agent]

    def _obs(self) -> dict[str, np.ndarray]:
        return {a: self.game.observation(self.state, self.game.agents.index(a)) for a in self.agents}

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        if seed is not None:
            self._rng = np.random.default_rng(seed)
            for i, a in enumerate(self.possible_agents):
                self._act_spaces[a].seed(seed + i)
        self.agents = list(self.possible_agents)
        self.state = self.game.sample_initial(self._rng)
        self.t = 0
        return self._obs(), {a: {} for a in self.agents}

    def restore(self, state: Hashable, t: int = 0) -> None:
        """Put the env back in a previously snapshotted ``state`` at step ``t``."""
        self.agents = list(self.possible_agents)
        self.state, self.t = state, t

    def step(
        self, actions: dict[str, int]
    ) -> tuple[
        dict[str, np.ndarray],
        dict[str, float],
        dict[str, bool],
        dict[str, bool],
        dict[str, dict[str, Any]],
    ]:
        joint = tuple(int(actions[a]) for a in self.possible_agents)
        self.state, rewards = self.game.sample_transition(self.state, joint, self._rng)
        self.t += 1
        done = self.game.is_terminal(self.state)
        trunc = not done and self.t >= self.game.horizon
        agents = self.agents
        obs = {a: self.game.observation(self.state, i) for i, a in enumerate(self.possible_agents) if a in agents}
        rew = {a: float(rewards[i]) for i, a in enumerate(self.possible_agents) if a in agents}
        terms = {a: done for a in agents}
        truncs = {a: trunc for a in agents}
        infos: dict[str, dict[str, Any]] = {a: {} for a in agents}
        if done or trunc:
            self.agents = []
        return obs, rew, terms, truncs, infos
