"""Exact 1-step adversarial power (Definition 1) and the power-regularised objective (Eq. 1).

Everything here is computed by enumeration over the game's exact transitions and the policy's
action distributions, memoised on states: it is the ground truth that learned estimates are
tested against. Definitions, for ego ``i``, co-player ``j``, joint policy ``π`` and discount ``γ``::

    Q_i(s, a)        = Σ_{s'} T(s'|s,a) [r_i(s,a) + γ V_i(s')]
    V_i(s)           = E_{a~π(s)} Q_i(s, a)                      (task value, U_task)
    power(i, j | s)  = V_i(s) - min_{a_j} E_{a_-j~π_-j(s)} Q_i(s, (a_j, a_-j))
    P_i(s)           = aggregate_j power(i, j | s)               (mean by default, Sec. 4.2)
    U_power_i(s)     = -Σ_t γ^t E[P_i(s_t)]   (states reached by unrolling π from s)
    U_i(s)           = U_task_i(s) + λ U_power_i(s)             (Eq. 1, R_power = -P)
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Hashable, Iterator
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from prcli.errors import unknown_choice
from prcli.exact.policies import Policy
from prcli.games.base import Game, JointAction

Aggregate = Literal["mean", "max", "sum"]

#: how the powers of several co-players over one ego combine into one penalty, over the last axis of
#: a ``(..., n_coplayers)`` array (Sec. 4.2 uses the mean); ``float(AGGREGATES[a](x))`` for one state
AGGREGATES: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "mean": lambda x: np.mean(x, axis=-1),
    "max": lambda x: np.max(x, axis=-1),
    "sum": lambda x: np.sum(x, axis=-1),
}


def check_aggregate(aggregate: str) -> Aggregate:
    """Validate an aggregation name over co-players."""
    if aggregate not in AGGREGATES:
        raise unknown_choice("aggregate", aggregate, AGGREGATES)
    return aggregate  # type: ignore[return-value]


def one_step_power(on_policy: ArrayLike | None, deviation_values: ArrayLike, weights: ArrayLike | None = None) -> np.ndarray:
    """THE power primitive (Definition 1): ``V_i(s) − min_{a_j} Q_i(s, a_j)``, over the last axis.

    Every power in prcli is this function of an on-policy value and the values of co-player j's
    deviations: exact power (:class:`ExactPower`), the SBPR game (``adversarial_games``), the branch
    engine's ground truth (``evaluate.engine``), rollout ground truth, PRIM's intrinsic reward and the
    learned adversary's reward (``train``).

    Args:
        on_policy: ``V_i(s)``, shape ``(...)``: the on-policy value, exact or estimated (PRIM uses the
            sampled step's ``r + γ V(s')``).
        deviation_values: ``(..., n)``: ego i's value when j plays each of ``n`` candidate actions (all
            of j's actions for exact power; one learned adversary's action for PRIM and its adversary).
        weights: j's on-policy action probabilities ``π_j(a)``, shape ``(n,)``. With weights, the
            on-policy value is ``Σ_a π_j(a) dev(a)`` and the power is computed as
            ``Σ_a π_j(a) (dev(a) − min dev)``: a sum of terms ≥ 0, so power ≥ 0 holds exactly in floating
            point too (``on_policy`` is then ignored and may be None).
    """
    dev = np.asarray(deviation_values, dtype=float)
    worst = dev.min(axis=-1)
    if weights is None:
        return np.asarray(on_policy, dtype=float) - worst
    w = np.asarray(weights, dtype=float)
    return np.asarray(math.fsum(float(p) * float(d - worst) for p, d in zip(w, dev, strict=True) if p > 0))


def aggregate_power(per_coplayer: np.ndarray, aggregate: Aggregate) -> np.ndarray:
    """Combine ``(..., n_coplayers)`` powers over one ego into the penalty ``P_i`` (mean, max or sum)."""
    return AGGREGATES[aggregate](np.asarray(per_coplayer, dtype=float))


def joint_actions(dists: list[np.ndarray]) -> Iterator[tuple[float, JointAction]]:
    """``(probability, joint action)`` over the support of independent per-agent distributions."""
    supports = [[(float(p[a]), a) for a in np.flatnonzero(p > 0)] for p in dists]
    for combo in itertools.product(*supports):
        prob = 1.0
        for p, _ in combo:
            prob *= p
        yield prob, tuple(int(a) for _, a in combo)


class ExactPower:
    """Memoised exact task values, power and regularised objective of one joint policy.

    Args:
        gamma: discount on task reward and on the power penalty (1.0 = the paper's undiscounted sums).
        aggregate: how powers over several co-players combine into one penalty.
    """

    def __init__(self, game: Game, policy: Policy, gamma: float = 1.0, aggregate: Aggregate = "mean") -> None:
        self.game, self.policy, self.gamma = game, policy, gamma
        self.aggregate = check_aggregate(aggregate)
        self._v: dict[tuple[Hashable, int], float] = {}
        self._upower: dict[tuple[Hashable, int], float] = {}

    def dists(self, state: Hashable) -> list[np.ndarray]:
        """Every agent's action distribution in ``state``."""
        return [self.policy.probs(k, state) for k in range(self.game.num_agents)]

    def q_value(self, state: Hashable, joint: JointAction, agent: int) -> float:
        """``Q_agent(state, joint)``: expected reward plus discounted task continuation."""
        return math.fsum(
            o.prob * (o.rewards[agent] + self.gamma * self.value(o.next_state, agent)) for o in self.game.transition(state, joint)
        )

    def expected_q(self, state: Hashable, agent: int, dists: list[np.ndarray]) -> float:
        """``E_{a~dists} Q_agent(state, a)`` for independent per-agent distributions."""
        return math.fsum(p * self.q_value(state, a, agent) for p, a in joint_actions(dists))

    def value(self, state: Hashable, agent: int) -> float:
        """Task value ``V_agent(state)`` under the policy."""
        if self.game.is_terminal(state):
            return 0.0
        key = (state, agent)
        if key not in self._v:
            self._v[key] = self.expected_q(state, agent, self.dists(state))
        return self._v[key]

    def deviation_values(self, state: Hashable, ego: int, coplayer: int) -> np.ndarray:
        """For each action ``a_j`` of ``coplayer``: ego's expected Q when ``j`` plays it for one step."""
        dists = self.dists(state)
        out = np.empty(self.game.num_actions(coplayer))
        for a in range(len(out)):
            dev = list(dists)
            dev[coplayer] = np.eye(len(out))[a]
            out[a] = self.expected_q(state, ego, dev)
        return out

    def power(self, state: Hashable, ego: int, coplayer: int) -> float:
        """1-step adversarial power of ``coplayer`` over ``ego`` in ``state`` (Definition 1)."""
        if self.game.is_terminal(state):
            return 0.0
        dev = self.deviation_values(state, ego, coplayer)
        return float(one_step_power(None, dev, weights=self.policy.probs(coplayer, state)))

    def aggregate_power(self, state: Hashable, ego: int) -> float:
        """The aggregate over co-players of their power over ``ego`` in ``state``."""
        powers = np.array([self.power(state, ego, j) for j in self.game.coplayers(ego)])
        return float(aggregate_power(powers, self.aggregate))

    def power_utility(self, state: Hashable, ego: int) -> float:
        """``U_power_ego(state)`` = minus the expected (discounted) sum of aggregate power on policy."""
        if self.game.is_terminal(state):
            return 0.0
        key = (state, ego)
        if key not in self._upower:
            cont = sum(
                p * o.prob * self.power_utility(o.next_state, ego)
                for p, a in joint_actions(self.dists(state))
                for o in self.game.transition(state, a)
            )
            self._upower[key] = -self.aggregate_power(state, ego) + self.gamma * cont
        return self._upower[key]

    def objective(self, state: Hashable, ego: int, lam: float) -> float:
        """Power-regularised objective ``U_task + λ U_power`` at ``state`` (Eq. 1)."""
        return self.value(state, ego) + lam * self.power_utility(state, ego)

    def initial_value(self, ego: int) -> float:
        """Task value of ``ego`` in expectation over the start-state distribution."""
        return math.fsum(p * self.value(s, ego) for p, s in self.game.initial_distribution())

    def initial_power_utility(self, ego: int) -> float:
        """``U_power`` of ``ego`` in expectation over the start-state distribution."""
        return math.fsum(p * self.power_utility(s, ego) for p, s in self.game.initial_distribution())
