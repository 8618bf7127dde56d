"""Ground-truth evaluation of trained (or scripted) policies: task reward, power, PR objective.

The paper (Sec. 7.2) determinises the policies, walks the on-policy trajectory and, at every step,
tries every action of every co-player, rolling all policies out to the end. On games whose reachable
state space can be enumerated this is exactly the dynamic programme of :class:`prcli.exact.power.ExactPower`
over the policies' (determinised) action distributions, and it is exact in expectation over
stochastic transitions and stochastic fixed co-players too — which is what we compute here.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Mapping
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from prcli.errors import PrcliError
from prcli.exact.power import Aggregate, ExactPower
from prcli.games.actors import Actor, is_determinised, observe
from prcli.games.base import Game


class ActorPolicy:
    """A tabular view of per-agent batched actors, memoised per state (``Policy`` protocol)."""

    def __init__(self, game: Game, actors: Mapping[int, Actor], deterministic: bool) -> None:
        self.game, self.actors, self.deterministic = game, actors, deterministic
        self._cache: dict[tuple[int, Hashable], np.ndarray] = {}

    def probs(self, agent: int, state: Hashable) -> np.ndarray:
        key = (agent, state)
        if key not in self._cache:
            p = np.asarray(self.actors[agent].probs([state], observe(self.game, [state], agent))[0], dtype=float)
            if is_determinised(self.actors[agent], self.deterministic):
                p = np.eye(len(p))[int(p.argmax())]
            self._cache[key] = p / p.sum()
        return self._cache[key]


@dataclass
class EvalResult:
    """Table 4's columns for one joint policy, with everything needed to reproduce them."""

    task_reward: float
    task_reward_per_agent: dict[str, float]
    power: dict[str, float]
    pr_objective: dict[str, float]
    greedy_actions: dict[str, str]
    lam: float
    episodes: int
    deterministic: bool
    #: how the ground truth was computed: ``exact`` (dynamic programme) or ``rollout`` (the branch-and-roll-out
    #: walk); named ``evaluator`` so it cannot be mistaken for the training method (eval.json before issue 11
    #: called it ``method``)
    evaluator: str = "exact"

    def to_json(self) -> dict[str, Any]:
        """The object ``prcli eval --json`` prints (``lambda`` spelled out)."""
        out = asdict(self)
        out["lambda"] = out.pop("lam")
        return out


def evaluate(
    game: Game,
    actors: Mapping[int, Actor],
    lam: float,
    *,
    deterministic: bool = True,
    gamma: float = 1.0,
    aggregate: Aggregate = "mean",
    episodes: int = 1,
    method: str = "auto",
    seed: int = 0,
) -> EvalResult:
    """Task reward, power on each agent (Σ_t aggregate 1-step power) and ``task - λ·power``.

    ``method`` is ``exact`` (dynamic programme over reachable states; ``episodes`` is then only
    recorded, any K gives the same numbers), ``rollout`` (the paper's branch-and-roll-out walk,
    :mod:`prcli.evaluate.rollout`, averaged over ``episodes``), or ``auto``: exact on enumerable games.
    """
    if method == "auto":
        method = "exact" if game.enumerable else "rollout"
    if method not in ("exact", "rollout"):
        raise PrcliError(f"unknown evaluation method {method!r}; expected one of ['auto', 'exact', 'rollout']")
    names = game.agents
    if method == "exact":
        ev = ExactPower(game, ActorPolicy(game, actors, deterministic), gamma, aggregate)
        task = {names[i]: _clean(ev.initial_value(i)) for i in range(game.num_agents)}
        power = {names[i]: _clean(-ev.initial_power_utility(i)) for i in range(game.num_agents)}
        start = game.initial_distribution()[0][1]
        first = [int(ev.policy.probs(i, start).argmax()) for i in range(game.num_agents)]
    else:
        from prcli.evaluate.rollout import rollout_power

        tasks, powers, states = rollout_power(
            game, actors, deterministic=deterministic, aggregate=aggregate, episodes=episodes, seed=seed
        )
        task = {names[i]: _clean(float(tasks[i])) for i in range(game.num_agents)}
        power = {names[i]: _clean(float(powers[i])) for i in range(game.num_agents)}
        start = states[0] if states else game.initial_distribution()[0][1]
        first = [int(actors[i].probs([start], observe(game, [start], i))[0].argmax()) for i in range(game.num_agents)]
    return EvalResult(
        task_reward=_clean(float(np.mean(list(task.values())))),
        task_reward_per_agent=task,
        power=power,
        pr_objective={a: _clean(task[a] - lam * power[a]) for a in names},
        greedy_actions={names[i]: game.action_names(i)[first[i]] for i in range(game.num_agents)},
        lam=lam,
        episodes=episodes,
        deterministic=deterministic,
        evaluator=method,
    )


def _clean(x: float) -> float:
    """Round away enumeration noise (and -0.0) so reports read exactly."""
    return round(x, 10) + 0.0 if math.isfinite(x) else x
