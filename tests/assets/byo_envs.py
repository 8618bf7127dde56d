"""Small PettingZoo envs for the adapter's tests (``--env byo_envs:NAME`` with tests/assets on sys.path).

``matrix_env`` wraps one of prcli's own games (so its power has an exact answer); the others are each
something the adapter must refuse with one line, or serve through the env's own state methods.
"""

from __future__ import annotations

import random
import threading
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv
from pettingzoo.utils.conversions import parallel_to_aec

from prcli.games import load_game
from prcli.games.to_pettingzoo import GameParallelEnv


def matrix_env(game: str = "attack_defense") -> GameParallelEnv:
    """A prcli game file as a PettingZoo env (deep-copyable, seeded by reset)."""
    return GameParallelEnv(load_game(game))


class Corridor(ParallelEnv[str, np.ndarray, int]):
    """Two walkers on a line of 5 cells; each is paid for the other's position (a deterministic 2-agent game)."""

    metadata = {"name": "corridor_v0"}

    def __init__(self, horizon: int = 6) -> None:
        self.possible_agents = ["a", "b"]
        self.agents: list[str] = []
        self.horizon = horizon
        self.pos = [0, 4]
        self.t = 0

    def observation_space(self, agent: str) -> spaces.Space[Any]:
        return spaces.Box(0, 4, shape=(2,), dtype=np.float32)

    def action_space(self, agent: str) -> spaces.Space[Any]:
        return spaces.Discrete(3, start=-1)  # left, stay, right

    def _obs(self) -> dict[str, np.ndarray]:
        return {a: np.array(self.pos, dtype=np.float32) for a in self.agents}

    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[dict[str, Any], dict[str, Any]]:
        self.agents, self.pos, self.t = list(self.possible_agents), [0, 4], 0
        return self._obs(), {a: {} for a in self.agents}

    def step(self, actions: dict[str, int]) -> Any:
        for k, a in enumerate(self.possible_agents):
            self.pos[k] = min(4, max(0, self.pos[k] + int(actions[a]) + self._noise()))
        self.t += 1
        rewards = {"a": float(self.pos[1]), "b": float(4 - self.pos[0])}
        done = self.t >= self.horizon
        obs, terms = self._obs(), {a: False for a in self.agents}
        truncs = {a: done for a in self.agents}
        infos: dict[str, dict[str, Any]] = {a: {} for a in self.agents}
        if done:
            self.agents = []
        return obs, rewards, terms, truncs, infos

    def _noise(self) -> int:
        return 0


def corridor(horizon: int = 6) -> Corridor:
    return Corridor(horizon)


class GlobalRandomCorridor(Corridor):
    """Steps draw from Python's module-level RNG: a deep copy of the env cannot replay them."""

    def _noise(self) -> int:
        return random.choice([-1, 0, 1])


def global_rng_env() -> GlobalRandomCorridor:
    return GlobalRandomCorridor()


class LockedCorridor(Corridor):
    """Holds a lock: ``copy.deepcopy`` refuses it."""

    def __init__(self) -> None:
        super().__init__()
        self.lock = threading.Lock()


def uncopyable_env() -> LockedCorridor:
    return LockedCorridor()


class OwnStateCorridor(LockedCorridor):
    """Uncopyable, but with its own snapshot()/restore(): the adapter uses those instead."""

    def snapshot(self) -> tuple[Any, ...]:
        return (tuple(self.pos), self.t, tuple(self.agents))

    def restore(self, snap: tuple[Any, ...]) -> None:
        pos, self.t, agents = snap
        self.pos, self.agents = list(pos), list(agents)


def own_state_env() -> OwnStateCorridor:
    return OwnStateCorridor()


class ContinuousCorridor(Corridor):
    def action_space(self, agent: str) -> spaces.Space[Any]:
        return spaces.Box(-1, 1, shape=(1,), dtype=np.float32)


def continuous_env() -> ContinuousCorridor:
    return ContinuousCorridor()


def aec_env() -> Any:
    return parallel_to_aec(Corridor())


def not_an_env() -> dict[str, int]:
    return {"agents": 2}


class TwoStep(ParallelEnv[str, np.ndarray, int]):
    """Two steps, no horizon attribute: the episode ends by ``terminations``, as the PettingZoo docs teach.

    Actions 0 (withhold) and 1 (help). Step 1: ``a`` earns ``b``'s action, ``b`` earns ``a``'s, and ``b``
    withholding ends the episode at once. Step 2: ``a`` earns twice ``b``'s action, ``b`` earns ``a``'s.
    With both helping: task 3 for ``a`` and 2 for ``b``; ``b``'s power over ``a`` is 3 at step 1 (withholding
    also ends the episode, 3 → 0) and 2 at step 2, 5 in all; ``a``'s power over ``b`` is 1 + 1 = 2.

    ``staggered``: ``a`` leaves after step 1 (terminated) and ``b`` alone plays step 2, earning 1 whatever it
    does: the episode ends only when both have left (task 1 for ``a`` and 2 for ``b``; power 1 and 1).
    """

    metadata = {"name": "two_step_v0"}

    def __init__(self, staggered: bool = False) -> None:
        self.possible_agents = ["a", "b"]
        self.agents: list[str] = []
        self.staggered = staggered
        self.t = 0

    def observation_space(self, agent: str) -> spaces.Space[Any]:
        return spaces.Box(0, 2, shape=(1,), dtype=np.float32)

    def action_space(self, agent: str) -> spaces.Space[Any]:
        return spaces.Discrete(2)

    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[dict[str, Any], dict[str, Any]]:
        self.agents, self.t = list(self.possible_agents), 0
        return {a: np.array([0.0], dtype=np.float32) for a in self.agents}, {a: {} for a in self.agents}

    def step(self, actions: dict[str, int]) -> Any:
        self.t += 1
        if self.staggered and self.t == 2:
            rewards = {"b": 1.0}
            terms = {"b": True}
        elif self.t == 1:
            rewards = {"a": float(actions["b"]), "b": float(actions["a"])}
            end = actions["b"] == 0
            terms = {"a": end or self.staggered, "b": end}
        else:
            rewards = {"a": 2.0 * actions["b"], "b": float(actions["a"])}
            terms = {a: True for a in self.agents}
        obs = {a: np.array([float(self.t)], dtype=np.float32) for a in self.agents}
        truncs = {a: False for a in self.agents}
        infos: dict[str, dict[str, Any]] = {a: {} for a in self.agents}
        self.agents = [a for a in self.agents if not terms[a]]
        return obs, rewards, terms, truncs, infos


def two_step(staggered: bool = False) -> TwoStep:
    return TwoStep(staggered)


class Endless(Corridor):
    """Never terminates nor truncates, and has no horizon attribute: the episode cap stops it."""

    def __init__(self) -> None:
        super().__init__()
        del self.horizon

    def step(self, actions: dict[str, int]) -> Any:
        for k, a in enumerate(self.possible_agents):
            self.pos[k] = min(4, max(0, self.pos[k] + int(actions[a])))
        rewards = {"a": float(self.pos[1]), "b": float(4 - self.pos[0])}
        no = {a: False for a in self.agents}
        return self._obs(), rewards, no, dict(no), {a: {} for a in self.agents}


def endless_env() -> Endless:
    return Endless()
