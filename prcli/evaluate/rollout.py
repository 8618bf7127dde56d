"""Ground truth by rollouts, for games too large to enumerate (the Overcooked kitchens).

The paper's evaluation (Sec. 7.2): walk the on-policy trajectory; at every step ``t``, for every
co-player ``j`` and every action ``b`` of ``j``, take the counterfactual step and roll every policy out
to the end; ``power_t(i, j)`` is ``i``'s on-policy return from ``t`` minus the minimum over ``b``.

With determinised policies and deterministic transitions every state has ONE future: the exact
values come from the lock-step branch engine (:func:`prcli.evaluate.engine.deviation_power` with k = 1:
one batched forward per agent per level, branches merging wherever they rejoin a state already
valued, values by backward induction).

Stochastic policies or transitions fall back to independent sampled rollouts, all in lock-step (a Monte Carlo
estimate whose ``min`` is biased low for few episodes; the paper determinises for this reason).
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence

import numpy as np

from prcli.evaluate.engine import deviation_power
from prcli.exact.power import Aggregate, aggregate_power, one_step_power
from prcli.games.actors import Actor, is_determinised, observe, sample_actions
from prcli.games.base import Game


def joint_actions_for(
    game: Game, states: Sequence[Hashable], actors: Mapping[int, Actor], rng: np.random.Generator, deterministic: bool
) -> np.ndarray:
    """``(n, N)`` joint actions: one batched forward per agent over ``states``."""
    joint = np.empty((len(states), game.num_agents), dtype=int)
    for i in range(game.num_agents):
        probs = actors[i].probs(states, observe(game, states, i))
        joint[:, i] = sample_actions(probs, rng, is_determinised(actors[i], deterministic))
    return joint


def on_policy_trajectory(
    game: Game, actors: Mapping[int, Actor], rng: np.random.Generator, deterministic: bool
) -> tuple[list[Hashable], np.ndarray, np.ndarray]:
    """States ``s_0..s_{T-1}``, joint actions ``(T, N)`` and rewards ``(T, N)`` of one episode."""
    state = game.sample_initial(rng)
    states: list[Hashable] = []
    joints, rewards = [], []
    while not game.is_terminal(state) and len(states) < game.horizon:
        joint = joint_actions_for(game, [state], actors, rng, deterministic)
        nxt, rew = game.step_batch([state], joint, rng)
        states.append(state)
        joints.append(joint[0])
        rewards.append(rew[0])
        state = nxt[0]
    n = game.num_agents
    return states, np.array(joints, dtype=int).reshape(-1, n), np.array(rewards).reshape(-1, n)


def deviation_branches(
    game: Game, states: Sequence[Hashable], joints: np.ndarray, rng: np.random.Generator
) -> list[tuple[int, int, int, Hashable, np.ndarray]]:
    """Every (t, j, b) with b ≠ the on-policy action: ``(t, j, b, next_state, rewards)``."""
    out = []
    for t, (s, a) in enumerate(zip(states, joints, strict=True)):
        for j in range(game.num_agents):
            for b in range(game.num_actions(j)):
                if b == a[j]:
                    continue
                cf = a.copy()
                cf[j] = b
                nxt, rew = game.step_batch([s], cf[None], rng)
                out.append((t, j, b, nxt[0], rew[0]))
    return out


def power_from_branches(
    game: Game,
    on_values: np.ndarray,
    branch_values: list[tuple[int, int, np.ndarray]],
    aggregate: Aggregate,
) -> np.ndarray:
    """Σ_t aggregate_j power_t(i, j) for every ego i, from on-policy returns-to-go ``(T, N)``."""
    return power_per_step(game, on_values, branch_values, aggregate).sum(axis=0)


def power_per_step(
    game: Game,
    on_values: np.ndarray,
    branch_values: list[tuple[int, int, np.ndarray]],
    aggregate: Aggregate,
) -> np.ndarray:
    """``(T, N)``: aggregate_j power_t(i, j) at every on-policy step t for every ego i.

    ``branch_values`` holds ``(t, j, value)``: ``value`` is the ``(N,)`` return of j's deviation at ``t``.
    """
    T, n = on_values.shape
    worst = np.repeat(on_values[:, None, :], n, axis=1)  # worst[t, j, i]: min over j's actions of i's value
    for t, j, v in branch_values:
        worst[t, j] = np.minimum(worst[t, j], v)
    power = one_step_power(on_values[:, None, :], worst[..., None])  # (T, j, i) >= 0: on-policy is among j's actions
    out = np.zeros((T, n))
    for i in range(n):
        out[:, i] = aggregate_power(power[:, game.coplayers(i), i], aggregate)
    return out


def episode_power(
    game: Game,
    actors: Mapping[int, Actor],
    rng: np.random.Generator,
    *,
    deterministic: bool = True,
    aggregate: Aggregate = "mean",
) -> tuple[list[Hashable], np.ndarray, np.ndarray, np.ndarray]:
    """One episode's states, rewards ``(T, N)``, return-to-go ``(T, N)`` and per-step power ``(T, N)``."""
    n = game.num_agents
    exact = game.deterministic_transitions and all(is_determinised(a, deterministic) for a in actors.values())
    if exact:  # the engine walks the on-policy trajectory itself, with its branches: one walk, not two
        engine, power = deviation_power(game, actors, [game.sample_initial(rng)], rng, aggregate=aggregate)
        states = [node[1] for node in engine.traj[0]]
        rewards = np.array(engine.traj_rewards[0], dtype=float).reshape(-1, n)
    else:
        states, joints, rewards = on_policy_trajectory(game, actors, rng, deterministic)
    if not states:
        return [], np.zeros((0, n)), np.zeros((0, n)), np.zeros((0, n))
    on_values = np.cumsum(rewards[::-1], axis=0)[::-1]  # return-to-go (undiscounted, as in Table 4)
    if exact:
        return states, rewards, on_values, power[0, : len(states)]
    branches = deviation_branches(game, states, joints, rng)
    returns = sampled_returns(game, actors, [s2 for *_, s2, _ in branches], rng, deterministic)
    bv = [(t, j, r + g) for (t, j, _, _, r), g in zip(branches, returns, strict=True)]
    return states, rewards, on_values, power_per_step(game, on_values, bv, aggregate)


def rollout_power(
    game: Game,
    actors: Mapping[int, Actor],
    *,
    deterministic: bool = True,
    aggregate: Aggregate = "mean",
    episodes: int = 1,
    seed: int = 0,
) -> tuple[np.ndarray, np.ndarray, list[Hashable]]:
    """Mean over episodes of every agent's task return and power; also the first episode's states."""
    rng = np.random.default_rng(seed)
    tasks, powers = [], []
    first_states: list[Hashable] = []
    for _ in range(episodes):
        states, _, on_values, per_step = episode_power(game, actors, rng, deterministic=deterministic, aggregate=aggregate)
        tasks.append(on_values[0] if len(on_values) else np.zeros(game.num_agents))
        powers.append(per_step.sum(axis=0))
        first_states = first_states or states
    return np.mean(tasks, axis=0), np.mean(powers, axis=0), first_states


def sampled_returns(
    game: Game, actors: Mapping[int, Actor], states: Sequence[Hashable], rng: np.random.Generator, deterministic: bool
) -> np.ndarray:
    """One sampled undiscounted return-to-go per start state, ``(n, N)``, all rolled out in lock-step."""
    return discounted_returns(game, actors, states, rng, deterministic, 1.0)[0]


def discounted_returns(
    game: Game,
    actors: Mapping[int, Actor],
    states: Sequence[Hashable],
    rng: np.random.Generator,
    deterministic: bool,
    gamma: float,
) -> tuple[np.ndarray, np.ndarray]:
    """One sampled continuation per start state, in lock-step: ``(undiscounted, γ-discounted)`` returns, each ``(n, N)``.

    Each step is one batched forward per agent over the rollouts still running.
    """
    current = list(states)
    total, disc = np.zeros((len(states), game.num_agents)), np.zeros((len(states), game.num_agents))
    live = [k for k, s in enumerate(current) if not game.is_terminal(s)]
    weight = 1.0
    for _ in range(game.horizon):
        if not live:
            break
        sub = [current[k] for k in live]
        nxt, rew = game.step_batch(sub, joint_actions_for(game, sub, actors, rng, deterministic), rng)
        total[live] += rew
        disc[live] += weight * rew
        weight *= gamma
        for k, s2 in zip(live, nxt, strict=True):
            current[k] = s2
        live = [k for k in live if not game.is_terminal(current[k])]
    return total, disc
