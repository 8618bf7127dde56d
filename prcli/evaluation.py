"""Ground-truth evaluation of trained (or scripted) policies: task reward, power, PR objective.

The paper (Sec. 7.2) determinises the policies, walks the on-policy trajectory and, at every step,
tries every action of every co-player, rolling all policies out to the end. On games whose reachable
state space can be enumerated this is exactly the dynamic programme of :class:`prcli.power.ExactPower`
over the policies' (determinised) action distributions, and it is exact in expectation over
stochastic transitions and stochastic fixed co-players too — which is what we compute here.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Mapping
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from prcli.actors import Actor, observe
from prcli.games.base import Game
from prcli.power import Aggregate, ExactPower


class ActorPolicy:
    """A tabular view of per-agent batched actors, memoised per state (``Policy`` protocol)."""

    def __init__(self, game: Game, actors: Mapping[int, Actor], deterministic: bool) -> None:
        self.game, self.actors, self.deterministic = game, actors, deterministic
        self._cache: dict[tuple[int, Hashable], np.ndarray] = {}

    def probs(self, agent: int, state: Hashable) -> np.ndarray:
        key = (agent, state)
        if key not in self._cache:
            p = np.asarray(self.actors[agent].probs([state], observe(self.game, [state], agent))[0], dtype=float)
            if self.deterministic:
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
    method: str = "exact-dp"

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
) -> EvalResult:
    """Exact task value, power on each agent (Σ_t aggregate 1-step power) and ``task - λ·power``.

    ``episodes`` is recorded for the report: the exact programme needs no sampling, so any K gives
    the same numbers (the K-episode Monte Carlo walk of the paper converges to them).
    """
    ev = ExactPower(game, ActorPolicy(game, actors, deterministic), gamma, aggregate)
    names = game.agents
    task = {names[i]: _clean(ev.initial_value(i)) for i in range(game.num_agents)}
    power = {names[i]: _clean(-ev.initial_power_utility(i)) for i in range(game.num_agents)}
    start = game.initial_distribution()[0][1]
    greedy = {names[i]: game.action_names(i)[int(ev.policy.probs(i, start).argmax())] for i in range(game.num_agents)}
    return EvalResult(
        task_reward=_clean(float(np.mean(list(task.values())))),
        task_reward_per_agent=task,
        power=power,
        pr_objective={a: _clean(task[a] - lam * power[a]) for a in names},
        greedy_actions=greedy,
        lam=lam,
        episodes=episodes,
        deterministic=deterministic,
    )


def _clean(x: float) -> float:
    """Round away enumeration noise (and -0.0) so reports read exactly."""
    return round(x, 10) + 0.0 if math.isfinite(x) else x
