"""Exact values of the two adversarial games: Definition 4's p-adversarial game and SBPR's game.

Both are evaluated by recursion on their *own* definitions (who acts when, and what the adversary
minimises), never through the power-regularised objective they are compared with, so that
``tests/test_theory.py`` can check the relations of ``docs/theory.md`` without tautology:

* p-adversarial game (Def. 4): with probability ``p`` Nature picks one step ``τ`` uniformly among
  the ``H(s)`` remaining steps and one co-player ``j`` uniformly; at ``τ`` only, ``j`` is replaced by
  the optimal one-step adversary against the ego. Exactly ``U_task + (p / H) U_power``.
* SBPR's game (Sec. 6.1, Alg. 1): one co-player ``j`` is drawn at the start; at *every* step,
  independently with probability ``p``, the adversary plays for ``j``, optimally for this game.
  Equal to ``U_task + p U_power`` only up to ``O(p²)`` when the horizon exceeds 1.
"""

from __future__ import annotations

import itertools
import math
from collections import deque
from collections.abc import Hashable, Iterable

import numpy as np

from prcli.errors import PrcliError, check_lambda
from prcli.exact.policies import Policy
from prcli.exact.power import ExactPower, joint_actions, one_step_power
from prcli.games.base import Game, JointAction

_IN_PROGRESS = -1


def all_joint_actions(game: Game) -> list[JointAction]:
    """Every joint action of ``game``, in lexicographic order."""
    return list(itertools.product(*(range(game.num_actions(k)) for k in range(game.num_agents))))


def successors(game: Game, state: Hashable) -> set[Hashable]:
    """States reachable in one step from ``state`` under *any* joint action (empty if terminal)."""
    if game.is_terminal(state):
        return set()
    return {o.next_state for a in all_joint_actions(game) for o in game.transition(state, a) if o.prob > 0}


def reachable_states(game: Game, starts: Iterable[Hashable] | None = None) -> list[Hashable]:
    """Every state reachable from ``starts`` (default: the start states) under any actions, BFS order."""
    frontier = deque(starts if starts is not None else (s for _, s in game.initial_distribution()))
    seen: dict[Hashable, None] = dict.fromkeys(frontier)
    while frontier:
        for nxt in successors(game, frontier.popleft()):
            if nxt not in seen:
                seen[nxt] = None
                frontier.append(nxt)
    return list(seen)


def remaining_steps(game: Game, state: Hashable, memo: dict[Hashable, int] | None = None) -> int:
    """``H(state)``: the maximum number of joint steps left, i.e. the depth of the transition tree.

    Works for any :class:`Game` (for a ``MarkovGame`` state ``(t, s)`` it is ``horizon - t``).
    Pass the same ``memo`` dict to share work across calls.

    Raises:
        PrcliError: if the transition graph from ``state`` has a cycle (no finite horizon).
    """
    memo = {} if memo is None else memo
    got = memo.get(state)
    if got == _IN_PROGRESS:
        raise PrcliError(f"game {game.name!r} has a transition cycle through state {state!r}; expected a finite horizon")
    if got is not None:
        return got
    memo[state] = _IN_PROGRESS
    nxt = successors(game, state)
    memo[state] = 0 if not nxt else 1 + max(remaining_steps(game, s, memo) for s in nxt)
    return memo[state]


def check_adversarial_args(game: Game, ego: int, p: float, gamma: float) -> None:
    """Reject an ego index, adversary probability or discount the adversarial games cannot use."""
    if game.num_agents < 2:
        raise PrcliError(f"adversarial games need at least 2 agents, got {game.num_agents} in {game.name!r}")
    if not isinstance(ego, int | np.integer) or not 0 <= ego < game.num_agents:
        raise PrcliError(f"ego must be an agent index in [0, {game.num_agents - 1}], got {ego!r}")
    check_lambda(p, upper=1.0, name="p")
    if not (math.isfinite(gamma) and 0.0 <= gamma <= 1.0):
        raise PrcliError(f"gamma must be in [0, 1], got {gamma}")


def p_adversarial_value(game: Game, policy: Policy, state: Hashable, ego: int, p: float, gamma: float = 1.0) -> float:
    """Ego's exact expected return in the p-adversarial game of ``game`` started at ``state`` (Def. 4).

    Args:
        game: the original game ``G``.
        policy: the joint on-policy behaviour ``π`` of every agent.
        state: the state the p-adversarial game starts at (its ``H`` counts the steps left from here).
        ego: index of the agent whose return is counted and whom the adversary attacks.
        p: probability that an adversary gets its single step this episode, in ``[0, 1]``.
        gamma: discount of ego's rewards.
    """
    check_adversarial_args(game, ego, p, gamma)
    if game.is_terminal(state):
        return 0.0
    ev = ExactPower(game, policy, gamma)
    horizon = remaining_steps(game, state)
    memo: dict[tuple[Hashable, int, int], float] = {}

    def deviated(s: Hashable, k: int, j: int) -> float:
        # ego's return from s when j is replaced by the one-step adversary k steps from now
        if game.is_terminal(s):
            return 0.0  # the episode ended before the adversary's step: nothing more to collect
        key = (s, k, j)
        if key not in memo:
            if k == 0:
                # after its one step everyone is back on policy, so the optimal adversary minimises
                # ego's on-policy Q over j's actions, the others playing π (Def. 1's min term)
                memo[key] = float(ev.deviation_values(s, ego, j).min())
            else:
                memo[key] = math.fsum(
                    pa * o.prob * (o.rewards[ego] + gamma * deviated(o.next_state, k - 1, j))
                    for pa, a in joint_actions(ev.dists(s))
                    for o in game.transition(s, a)
                )
        return memo[key]

    coplayers = game.coplayers(ego)
    attacked = math.fsum(deviated(state, tau, j) for tau in range(horizon) for j in coplayers)
    return (1.0 - p) * ev.value(state, ego) + p * attacked / (horizon * len(coplayers))


class SBPRGame:
    """Ego's exact value in SBPR's game against one co-player ``coplayer`` (Sec. 6.1, Alg. 1).

    At every step, independently with probability ``p``, ``coplayer``'s action is replaced by the
    adversary's; the adversary is optimal for this game, so it minimises ego's value ``W`` of the
    game itself, not the on-policy task value::

        Q^W(s, a) = Σ_{s'} T(s'|s, a) [r_ego(s, a) + γ W(s')]
        W(s)      = (1 - p) E_{a~π} Q^W(s, a) + p min_{a_j} E_{a_-j~π} Q^W(s, (a_j, a_-j))
    """

    def __init__(self, game: Game, policy: Policy, ego: int, coplayer: int, p: float, gamma: float = 1.0) -> None:
        check_adversarial_args(game, ego, p, gamma)
        if coplayer == ego or not 0 <= coplayer < game.num_agents:
            raise PrcliError(f"coplayer must be an agent index other than ego {ego}, got {coplayer!r}")
        self.game, self.policy, self.ego, self.coplayer = game, policy, ego, coplayer
        self.p, self.gamma = float(p), float(gamma)
        self._w: dict[Hashable, float] = {}

    def q_value(self, state: Hashable, joint: JointAction) -> float:
        """``Q^W(state, joint)``: ego's reward plus the discounted value of this game afterwards."""
        return math.fsum(
            o.prob * (o.rewards[self.ego] + self.gamma * self.value(o.next_state)) for o in self.game.transition(state, joint)
        )

    def deviation_values(self, state: Hashable) -> np.ndarray:
        """For each action of the co-player: ``E_{a_-j~π} Q^W`` when it plays that action now."""
        dists = [self.policy.probs(k, state) for k in range(self.game.num_agents)]
        n = self.game.num_actions(self.coplayer)
        out = np.empty(n)
        for a in range(n):
            dists[self.coplayer] = np.eye(n)[a]
            out[a] = math.fsum(pa * self.q_value(state, joint) for pa, joint in joint_actions(dists))
        return out

    def value(self, state: Hashable) -> float:
        """``W(state)``: ego's exact expected return in this game from ``state``."""
        if self.game.is_terminal(state):
            return 0.0
        if state not in self._w:
            dev = self.deviation_values(state)
            pj = self.policy.probs(self.coplayer, state)
            on_policy = math.fsum(float(q) * float(d) for q, d in zip(pj, dev, strict=True) if q > 0)
            self._w[state] = (1.0 - self.p) * on_policy + self.p * float(dev.min())
        return self._w[state]

    def power(self, state: Hashable) -> float:
        """Co-player's 1-step power over ego measured against ``W``: ``E_π Q^W - min_{a_j} E Q^W`` (≥ 0)."""
        if self.game.is_terminal(state):
            return 0.0
        return float(one_step_power(None, self.deviation_values(state), weights=self.policy.probs(self.coplayer, state)))

    def adversary_action(self, state: Hashable) -> int:
        """The optimal adversary's action in ``state`` (lowest index on ties)."""
        return int(np.argmin(self.deviation_values(state)))


def sbpr_value(game: Game, policy: Policy, state: Hashable, ego: int, p: float, gamma: float = 1.0) -> float:
    """Ego's exact expected return in SBPR's game from ``state``: the mean over co-players ``j`` of ``W_j``.

    Args:
        game: the original game.
        policy: the joint on-policy behaviour ``π`` of every agent.
        state: the state the game starts at.
        ego: index of the agent whose return is counted and whom the adversary attacks.
        p: per-step probability that the adversary replaces the chosen co-player, in ``[0, 1]``.
        gamma: discount of ego's rewards.
    """
    check_adversarial_args(game, ego, p, gamma)
    coplayers = game.coplayers(ego)
    return math.fsum(SBPRGame(game, policy, ego, j, p, gamma).value(state) for j in coplayers) / len(coplayers)
