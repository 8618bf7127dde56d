"""Ground truth of *stochastic* policies (Definition 1 as an expectation), with error bars and a bias bracket.

The paper determinises its converged policies, so that every state has one future. Our learned
kitchen policies are not converged (greedy probabilities 0.5-0.9 along the episode), and PRIM's
critic learns the values of the stochastic policies it trains with, so "the truth" PRIM should match
is the power of the stochastic policies:

    power_t(i, j) = V_i(s_t) − min_b Q_i(s_t, a_j = b),   V and Q expectations over π (and over s_t's episode)

estimated along sampled on-policy episodes with ``samples`` independent rollouts per value. The plain
plug-in ``V̂ − min_b Q̂_b`` is biased *high* (the min of noisy means is below the min of the means); the
cross-fitted estimate, which picks ``b*`` on one half of the rollouts and values it on the other
(both ways, averaged), is biased *low* (``Q(b*) ≥ min_b Q(b)``). The two bracket the expected power,
and they close as ``samples`` grows. Confidence intervals are over episodes (normal, 95%).

Every rollout of an episode runs in lock-step: one batched forward per agent per step over all of them.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from prcli.errors import PrcliError
from prcli.evaluate.rollout import joint_actions_for, on_policy_trajectory, sampled_returns
from prcli.exact.power import Aggregate, aggregate_power, one_step_power
from prcli.games.actors import Actor
from prcli.games.base import Game


@dataclass
class StochasticPower:
    """Per agent: episode task return and Σ_t power (plug-in, cross-fitted), mean and 95% half-width over episodes."""

    agents: tuple[str, ...]
    episodes: int
    samples: int
    task: np.ndarray  # (episodes, N)
    power_plugin: np.ndarray  # (episodes, N): Σ_t power, biased high
    power_crossfit: np.ndarray  # (episodes, N): Σ_t power, biased low
    per_step_plugin: np.ndarray  # (episodes, T, N), 0 after an episode's end

    def to_json(self) -> dict[str, Any]:
        def stat(x: np.ndarray) -> dict[str, dict[str, float]]:
            half = 1.96 * x.std(axis=0, ddof=1) / np.sqrt(len(x)) if len(x) > 1 else np.full(x.shape[1], np.nan)
            rows = zip(self.agents, x.mean(0), half, strict=True)
            return {a: {"mean": round(float(m), 4), "ci95": round(float(h), 4)} for a, m, h in rows}

        return {
            "episodes": self.episodes,
            "samples": self.samples,
            "task_reward": stat(self.task),
            "power_plugin": stat(self.power_plugin),
            "power_crossfit": stat(self.power_crossfit),
            "note": "power of the stochastic policies (Def. 1 in expectation); plug-in is biased high, "
            "cross-fitted biased low: the two bracket it",
        }


def stochastic_power(
    game: Game,
    actors: Mapping[int, Actor],
    *,
    episodes: int = 5,
    samples: int = 8,
    aggregate: Aggregate = "mean",
    seed: int = 0,
) -> StochasticPower:
    """Estimate the stochastic policies' task return and power along ``episodes`` sampled episodes."""
    if samples < 2 or samples % 2:
        raise PrcliError(f"--samples must be an even number >= 2 (the cross-fitted estimate splits them), got {samples}")
    if episodes < 1:
        raise PrcliError(f"--episodes must be >= 1, got {episodes}")
    rng = np.random.default_rng(seed)
    n, h = game.num_agents, game.horizon
    task = np.zeros((episodes, n))
    plug, cross = np.zeros((episodes, n)), np.zeros((episodes, n))
    per_step = np.zeros((episodes, h, n))
    for e in range(episodes):
        states, _, rewards = on_policy_trajectory(game, actors, rng, deterministic=False)
        task[e] = rewards.sum(axis=0)
        if not states:
            continue
        # one row per (t, variant, sample): variant 0 = on policy, then (j, b) for every co-player action
        variants = [None, *[(j, b) for j in range(n) for b in range(game.num_actions(j))]]
        starts, plan = [], []
        for t, s in enumerate(states):
            for v in range(len(variants)):
                starts.extend([s] * samples)
                plan.extend([(t, v)] * samples)
        joint = joint_actions_for(game, starts, actors, rng, deterministic=False)
        for row, (_, v) in enumerate(plan):
            if variants[v] is not None:
                j, b = variants[v]  # type: ignore[misc]
                joint[row, j] = b
        nxt, rew = game.step_batch(starts, joint, rng)
        returns = rew + sampled_returns(game, actors, nxt, rng, deterministic=False)  # (rows, N)
        values = returns.reshape(len(states), len(variants), samples, n)  # [t, variant, sample, agent]
        offsets = np.cumsum([1, *[game.num_actions(j) for j in range(n)]])
        for i in range(n):
            p_plug, p_cross = [], []
            for j in game.coplayers(i):
                q = values[:, offsets[j] : offsets[j] + game.num_actions(j), :, i]  # (T, |A_j|, samples)
                v_on = values[:, 0, :, i]  # (T, samples)
                p_plug.append(one_step_power(v_on.mean(axis=1), q.mean(axis=2)))
                half = samples // 2
                folds = []
                for pick, judge in ((slice(0, half), slice(half, None)), (slice(half, None), slice(0, half))):
                    best = q[:, :, pick].mean(axis=2).argmin(axis=1)  # b* chosen on one half
                    q_judge = q[:, :, judge].mean(axis=2)[np.arange(len(states)), best]  # valued on the other
                    folds.append(one_step_power(v_on[:, judge].mean(axis=1), q_judge[:, None]))
                p_cross.append(np.mean(folds, axis=0))
            step_plug = aggregate_power(np.stack(p_plug, axis=1), aggregate)
            step_cross = aggregate_power(np.stack(p_cross, axis=1), aggregate)
            per_step[e, : len(states), i] = step_plug
            plug[e, i], cross[e, i] = step_plug.sum(), step_cross.sum()
    return StochasticPower(game.agents, episodes, samples, task, plug, cross, per_step)


def ground_truth(
    game: Game,
    actors: Mapping[int, Actor],
    lam: float,
    *,
    stochastic: bool,
    episodes: int = 1,
    samples: int = 1,
    aggregate: Aggregate = "mean",
) -> dict[str, Any]:
    """What ``prcli eval`` reports and writes: the ground truth of ``actors`` (determinised or sampled).

    With ``samples`` > 1 (stochastic policies on a game evaluated by rollouts) the bracketing estimate of
    :func:`stochastic_power` is added under ``"stochastic"``, beside the one-rollout-per-branch numbers.
    """
    from prcli.evaluate.evaluation import evaluate

    if samples != 1 and not (stochastic and not game.enumerable):
        raise PrcliError("--samples applies to --stochastic evaluation by rollouts (games that are not enumerable)")
    res = evaluate(game, actors, lam, deterministic=not stochastic, aggregate=aggregate, episodes=episodes).to_json()
    if samples != 1:
        est = stochastic_power(game, actors, episodes=episodes, samples=samples, aggregate=aggregate).to_json()
        res["stochastic"] = est
    return res
