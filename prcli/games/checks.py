"""Conformance checks every game in ``envs/`` must pass (modelled on PettingZoo's own tests)."""

from __future__ import annotations

import math
from collections.abc import Hashable, Sequence

import numpy as np
from pettingzoo.test import parallel_api_test

from prcli.games.base import Game, Outcome
from prcli.games.to_pettingzoo import GameParallelEnv


def _random_rollout(game: Game, seed: int, steps: int) -> list[tuple[Hashable, tuple[float, ...]]]:
    env = GameParallelEnv(game)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    out: list[tuple[Hashable, tuple[float, ...]]] = []
    for _ in range(steps):
        if not env.agents:
            env.reset()
        acts = {a: int(rng.integers(game.num_actions(i))) for i, a in enumerate(game.agents)}
        _, rew, *_ = env.step(acts)
        out.append((_seen(game, env.state), tuple(rew.values())))
    return out


def _seen(game: Game, state: Hashable) -> Hashable:
    """``state`` itself, or for opaque snapshots (``value_states`` False) what the agents observe of it."""
    if game.value_states:
        return state
    return tuple(game.observation(state, i).tobytes() for i in range(game.num_agents))


def _same_outcomes(game: Game, first: Sequence[Outcome], second: Sequence[Outcome]) -> bool:
    if game.value_states:
        return first == second
    key = [[(o.prob, o.rewards, _seen(game, o.next_state)) for o in outs] for outs in (first, second)]
    return key[0] == key[1]


def check_transitions(game: Game, *, max_states: int = 200) -> None:
    """Transitions are pure, their probabilities sum to 1 and observations have the declared shape."""
    frontier = [s for _, s in game.initial_distribution()]
    seen: set[Hashable] = set()
    while frontier and len(seen) < max_states:
        s = frontier.pop()
        if s in seen or game.is_terminal(s):
            continue
        seen.add(s)
        before = hash(s)
        for i in range(game.num_agents):
            obs = game.observation(s, i)
            if obs.shape != game.observation_shape(i) or obs.dtype != np.float32:
                raise AssertionError(f"{game.name}: observation of agent {i} has {obs.shape}/{obs.dtype}")
        rng = np.random.default_rng(len(seen))
        joint = tuple(int(rng.integers(game.num_actions(i))) for i in range(game.num_agents))
        first, second = game.transition(s, joint), game.transition(s, joint)
        if hash(s) != before or not _same_outcomes(game, first, second):
            raise AssertionError(f"{game.name}: transition from {s!r} is not pure")
        if game.deterministic_transitions and len(first) != 1:
            raise AssertionError(f"{game.name}: declares deterministic transitions but {s!r} has {len(first)} outcomes")
        if not math.isclose(sum(o.prob for o in first), 1.0, abs_tol=1e-9):
            raise AssertionError(f"{game.name}: outcome probabilities from {s!r} do not sum to 1")
        frontier.extend(o.next_state for o in first)


def check_game(game: Game, *, num_cycles: int = 200) -> None:
    """Run PettingZoo's ``parallel_api_test``, a seed-determinism test and the transition checks."""
    parallel_api_test(GameParallelEnv(game), num_cycles=num_cycles)
    if _random_rollout(game, 7, 50) != _random_rollout(game, 7, 50):
        raise AssertionError(f"{game.name}: two envs seeded alike diverged")
    check_transitions(game)
