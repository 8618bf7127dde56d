"""The Coin Division game of Section 7.1, in the project's documented reading.

| agents | actions | observation | horizon |
|---|---|---|---|
| divider ``P0``, accepters ``P1..P3`` | allocations (divider); accept/reject per own bin | ``(1,)`` zeros | 1 |

The paper's text is ambiguous; prcli reads it as a *simultaneous* one-shot game. The divider's action
is an allocation of ``coins`` indistinguishable coins over the bins (named ``c0-c1-...``, e.g.
``0-0-0-0-0-5``). An accepter's action says, for each bin it belongs to (in bin order), whether it
accepts (``A``) or rejects (``R``), e.g. ``AAR``. On policy, each accepter accepts each of its bins
independently with probability ``accept_prob``. Fully cooperative: every agent receives the team reward
``Σ_b coins_b · |b| · [every accepter in b accepts]`` (the divider never rejects its own bins).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Hashable, Mapping, Sequence
from typing import Any, ClassVar

import numpy as np

from prcli.errors import GameFileError, unknown_keys
from prcli.games.base import JointAction, OneShotGame, Outcome
from prcli.games.matrix import END


def allocations(coins: int, bins: int) -> list[tuple[int, ...]]:
    """Every way to put ``coins`` indistinguishable coins into ``bins`` bins, lexicographic."""
    return [c for c in itertools.product(range(coins + 1), repeat=bins) if sum(c) == coins]


class CoinDivisionGame(OneShotGame):
    """The divider allocates coins over bins; accepters can veto the bins they belong to."""

    #: the keys of a ``type = "coin_division"`` file (envs/README.md); any other is an error
    SPEC_KEYS: ClassVar[frozenset[str]] = frozenset(
        {"type", "name", "version", "players", "divider", "coins", "bins", "accept_prob"}
    )

    def __init__(
        self,
        name: str,
        agents: tuple[str, ...],
        bins: Sequence[Sequence[str]],
        coins: int,
        accept_prob: float,
        divider: str,
    ) -> None:
        self.name = name
        self.agents = tuple(agents)
        self.bins = tuple(tuple(b) for b in bins)
        self.coins = coins
        self.accept_prob = accept_prob
        self.divider = self.agents.index(divider)
        self._allocations = allocations(coins, len(self.bins))
        # for each accepter, the bins it may veto (the divider's own membership is never a veto)
        self._member_bins = [
            () if i == self.divider else tuple(b for b, members in enumerate(self.bins) if agent in members)
            for i, agent in enumerate(self.agents)
        ]
        self._accept_actions = [tuple(itertools.product((True, False), repeat=len(m))) for m in self._member_bins]
        p = accept_prob
        self._accept_probs = [
            np.array([math.prod(p if ok else 1 - p for ok in acts) for acts in self._accept_actions[i]])
            for i in range(len(self.agents))
        ]
        self._reward_cache: dict[JointAction, float] = {}

    @classmethod
    def from_spec(cls, name: str, spec: Mapping[str, Any]) -> CoinDivisionGame:
        """Build from a parsed game file, collecting every problem into one :class:`GameFileError`."""
        problems = unknown_keys(spec, cls.SPEC_KEYS)
        agents = spec.get("players")
        if not isinstance(agents, list) or len(agents) < 2 or not all(isinstance(a, str) for a in agents):
            problems.append(f"'players' must list at least 2 player names, got {agents!r}")
            raise GameFileError(f"{name}: " + "; ".join(problems))
        if len(set(agents)) != len(agents):
            problems.append(f"players: duplicate names in {agents}")
        divider = spec.get("divider", agents[0])
        if divider not in agents:
            problems.append(f"divider: {divider!r} is not one of the players {agents}")
        bins = spec.get("bins")
        if not isinstance(bins, list) or not bins or not all(isinstance(b, list) for b in bins):
            problems.append(f"bins: expected a non-empty list of lists of player names, got {bins!r}")
            bins = []
        for k, members in enumerate(bins):
            unknown = [m for m in members if m not in agents]
            if unknown:
                problems.append(f"bins[{k}]: unknown players {unknown}; expected names from {agents}")
        coins = spec.get("coins")
        if not isinstance(coins, int) or isinstance(coins, bool) or coins < 1:
            problems.append(f"coins: expected an integer >= 1, got {coins!r}")
        p = spec.get("accept_prob")
        if not isinstance(p, int | float) or isinstance(p, bool) or not math.isfinite(p) or not 0 <= p <= 1:
            problems.append(f"accept_prob: expected a probability in [0, 1], got {p!r}")
        if problems:
            raise GameFileError(f"{name}: " + "; ".join(problems))
        return cls(name, tuple(agents), bins, int(coins), float(p), divider)  # type: ignore[arg-type]

    def action_names(self, agent: int) -> tuple[str, ...]:
        if agent == self.divider:
            return tuple("-".join(map(str, c)) for c in self._allocations)
        return tuple("".join("A" if ok else "R" for ok in acts) for acts in self._accept_actions[agent])

    def team_reward(self, joint_action: JointAction) -> float:
        """``Σ_b coins_b · |b| · [every accepter in b accepts]`` for one joint action (memoised)."""
        cached = self._reward_cache.get(joint_action)
        if cached is not None:
            return cached
        alloc = self._allocations[joint_action[self.divider]]
        vetoed: set[int] = set()
        for agent, action in enumerate(joint_action):
            if agent == self.divider:
                continue
            for bin_id, ok in zip(self._member_bins[agent], self._accept_actions[agent][action], strict=True):
                if not ok:
                    vetoed.add(bin_id)
        reward = float(sum(c * len(self.bins[b]) for b, c in enumerate(alloc) if b not in vetoed))
        self._reward_cache[joint_action] = reward
        return reward

    def transition(self, state: Hashable, joint_action: JointAction) -> Sequence[Outcome]:
        r = self.team_reward(joint_action)
        return [Outcome(1.0, END, (r,) * self.num_agents)]

    def default_policy_probs(self, agent: int, state: Hashable) -> np.ndarray:
        if agent == self.divider:
            return super().default_policy_probs(agent, state)
        return self._accept_probs[agent].copy()
