"""Pure power-regularising equilibria (Definition 3) of small finite games, by backward induction.

States reachable from the start under any actions are processed leaves first (increasing number of
remaining steps). At each state the continuation policy is already fixed, so agent ``i``'s
regularised objective there is a local stage payoff (Eq. 1 unrolled one step)::

    U_i(s) = E_{a~π(s)}[r_i + γ U_i(s')] - λ P_i(s),   P_i(s) = aggregate_j power(i, j | s)

A pure profile is a stage equilibrium when no agent can raise its ``U_i(s)`` by *any* mixed action
at ``s`` (the others fixed). The power term's ``min`` makes ``U_i`` concave piecewise-linear in the
mixed action, so a mixture can beat every pure deviation; we find the best one exactly with an LP.
Deviations are local, one state at a time, as in the backward-induction proof of Theorem 1.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Hashable
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import linprog

from prcli.errors import PrcliError, check_lambda
from prcli.exact.policies import DefaultPolicy, TabularPolicy
from prcli.exact.power import Aggregate, ExactPower, check_aggregate
from prcli.exact.state_space import DEFAULT_MAX_PAIRS, DEFAULT_MAX_STATES, StateSpace, bounded_state_space
from prcli.games.base import Game, JointAction

TOL = 1e-9


@dataclass
class PREResult:
    """Outcome of :func:`find_pure_pre`.

    Attributes:
        found: whether a pure λ-PRE was found.
        policy: the pure equilibrium (one-hot rows at every reachable non-terminal state), or None.
        values: each agent's regularised objective ``U_i`` at the start distribution, or None.
        failed_state: the state where no pure profile is a stage equilibrium, or None.
        definitive: True when found, or when every state after ``failed_state`` had a unique pure
            stage equilibrium, so that no pure PRE exists at all (not only under the selection rule).
        message: a one-line, human-readable verdict.
        ambiguous_states: states where several pure stage equilibria existed (the selection rule chose).
    """

    found: bool
    policy: TabularPolicy | None
    values: tuple[float, ...] | None
    failed_state: Hashable | None
    definitive: bool
    message: str
    ambiguous_states: tuple[Hashable, ...] = field(default_factory=tuple)


@dataclass(frozen=True)
class _Stage:
    """Ego-indexed continuation payoffs of every joint action at one state."""

    task: dict[JointAction, np.ndarray]  # Q^task_i(s, a) for every agent i
    reg: dict[JointAction, np.ndarray]  # Σ T (r_i + γ U_i(s')) for every agent i


def _stage(game: Game, ev: ExactPower, state: Hashable, lam: float) -> _Stage:
    task: dict[JointAction, np.ndarray] = {}
    reg: dict[JointAction, np.ndarray] = {}
    agents = range(game.num_agents)
    for a in itertools.product(*(range(game.num_actions(k)) for k in agents)):
        outcomes = game.transition(state, a)
        task[a] = np.array([ev.q_value(state, a, i) for i in agents])
        reg[a] = np.array(
            [math.fsum(o.prob * (o.rewards[i] + ev.gamma * ev.objective(o.next_state, i, lam)) for o in outcomes) for i in agents]
        )
    return _Stage(task, reg)


def _concave_form(
    game: Game, stage: _Stage, profile: JointAction, i: int, lam: float, aggregate: Aggregate
) -> tuple[np.ndarray, list[np.ndarray], np.ndarray]:
    """``U_i(x) = c·x + λ Σ_k w_k min_col (x @ M_k)[col]`` for agent ``i``'s mixed action ``x``.

    ``M_j[a, a_j']`` is ``Q^task_i`` when ``i`` plays ``a`` and co-player ``j`` plays ``a_j'`` (the
    others as in ``profile``). For "max" the single block stacks every co-player's columns.
    """
    coplayers = game.coplayers(i)
    n_i = game.num_actions(i)

    def joint(a: int, j: int | None = None, aj: int = 0) -> JointAction:
        out = list(profile)
        out[i] = a
        if j is not None:
            out[j] = aj
        return tuple(out)

    q_task = np.array([stage.task[joint(a)][i] for a in range(n_i)])
    q_reg = np.array([stage.reg[joint(a)][i] for a in range(n_i)])
    blocks = [
        np.array([[stage.task[joint(a, j, aj)][i] for aj in range(game.num_actions(j))] for a in range(n_i)]) for j in coplayers
    ]
    if aggregate == "max":  # max_j (V - min_j') = V - min over every (j, a_j') column
        return q_reg - lam * q_task, [np.hstack(blocks)], np.ones(1)
    weights = np.full(len(blocks), 1.0 / len(blocks) if aggregate == "mean" else 1.0)
    return q_reg - lam * weights.sum() * q_task, blocks, weights


def _evaluate(x: np.ndarray, c: np.ndarray, blocks: list[np.ndarray], weights: np.ndarray, lam: float) -> float:
    return float(c @ x + lam * sum(w * float((x @ m).min()) for w, m in zip(weights, blocks, strict=True)))


def _best_mixed(c: np.ndarray, blocks: list[np.ndarray], weights: np.ndarray, lam: float) -> float:
    """The maximum of the concave stage payoff over the simplex: best pure action, refined by an LP."""
    n = len(c)
    best = max(_evaluate(np.eye(n)[a], c, blocks, weights, lam) for a in range(n))
    if lam == 0.0 or n == 1:
        return best  # linear: a pure action is optimal
    # variables [x_0..x_{n-1}, z_0..z_{K-1}]; maximise c·x + λ Σ w_k z_k, z_k <= (x @ M_k)[col] for every col
    k = len(blocks)
    rows = []
    for b, m in enumerate(blocks):
        for col in range(m.shape[1]):
            row = np.zeros(n + k)
            row[:n] = -m[:, col]
            row[n + b] = 1.0
            rows.append(row)
    res = linprog(
        -np.concatenate([c, lam * weights]),
        A_ub=np.array(rows),
        b_ub=np.zeros(len(rows)),
        A_eq=np.concatenate([np.ones(n), np.zeros(k)])[None, :],
        b_eq=[1.0],
        bounds=[(0, None)] * n + [(None, None)] * k,
        method="highs",
    )
    if res.status != 0:  # internal invariant: a bounded, feasible LP
        raise RuntimeError(f"stage LP failed: {res.message}")
    x = np.clip(res.x[:n], 0.0, None)
    # re-evaluate exactly at the LP's point so solver tolerance never creates a spurious improvement
    return max(best, _evaluate(x / x.sum(), c, blocks, weights, lam))


def _stage_equilibria(game: Game, stage: _Stage, lam: float, aggregate: Aggregate) -> list[tuple[JointAction, np.ndarray]]:
    """Every pure stage equilibrium with each agent's regularised value ``U_i(s)`` there."""
    out = []
    for profile in stage.task:
        values = np.empty(game.num_agents)
        for i in range(game.num_agents):
            c, blocks, weights = _concave_form(game, stage, profile, i, lam, aggregate)
            values[i] = _evaluate(np.eye(len(c))[profile[i]], c, blocks, weights, lam)
            if _best_mixed(c, blocks, weights, lam) > values[i] + TOL * (1.0 + abs(values[i])):
                break
        else:
            out.append((profile, values))
    return out


def find_pure_pre(
    game: Game,
    lam: float,
    gamma: float = 1.0,
    aggregate: Aggregate = "mean",
    *,
    max_states: int = DEFAULT_MAX_STATES,
    max_pairs: int = DEFAULT_MAX_PAIRS,
) -> PREResult:
    """Find a pure λ-power-regularising equilibrium (Definition 3) by backward induction.

    Among several pure stage equilibria at a state, the one with the highest total regularised value
    ``Σ_i U_i(s)`` is kept (ties: first joint action in lexicographic order).

    Args:
        game: a small finite game (every reachable state and joint action is enumerated).
        lam: the regularisation weight λ >= 0.
        gamma: discount on task reward and on the power penalty, in [0, 1].
        aggregate: how powers over several co-players combine ("mean", "sum" or "max").
        max_states: refuse (:class:`~prcli.exact.state_space.StateSpaceTooLarge`) a game with more reachable states.
        max_pairs: refuse a game with more (non-terminal state, joint action) pairs, each a stage payoff.
    """
    lam = check_lambda(lam)
    aggregate = check_aggregate(aggregate)
    if not (math.isfinite(gamma) and 0.0 <= gamma <= 1.0):
        raise PrcliError(f"gamma must be in [0, 1], got {gamma}")
    if game.num_agents < 2:
        raise PrcliError(f"power needs at least 2 agents, got {game.num_agents} in {game.name!r}")
    space = bounded_state_space(game, command="prcli equilibrium", max_states=max_states, max_pairs=max_pairs)
    with space.installed():
        return _backward_induction(game, space, lam, gamma, aggregate)


def _backward_induction(game: Game, space: StateSpace, lam: float, gamma: float, aggregate: Aggregate) -> PREResult:
    """Stage equilibria leaves first (each level's states never feed each other)."""
    space.leaves_first()  # fills space.depth, iteratively
    states = [s for s in space.states if not game.is_terminal(s)]  # breadth-first order within a level
    depth = space.depth
    levels = sorted({depth[s] for s in states})
    table: dict[tuple[int, Hashable], np.ndarray] = {}
    ambiguous: list[Hashable] = []
    for level in levels:
        # states of one level never feed each other, so one evaluator serves them all
        ev = ExactPower(game, TabularPolicy(table, DefaultPolicy(game)), gamma, aggregate)
        for state in (s for s in states if depth[s] == level):
            eqs = _stage_equilibria(game, _stage(game, ev, state, lam), lam, aggregate)
            if not eqs:
                return _failure(game, space, lam, state, ambiguous)
            if len(eqs) > 1:
                ambiguous.append(state)
            profile, _ = max(eqs, key=lambda e: round(float(e[1].sum()), 9))  # max keeps the first on ties
            for i, a in enumerate(profile):
                table[(i, state)] = np.eye(game.num_actions(i))[a]
    policy = TabularPolicy(table, DefaultPolicy(game))
    ev = ExactPower(game, policy, gamma, aggregate)
    values = tuple(ev.initial_value(i) + lam * ev.initial_power_utility(i) for i in range(game.num_agents))
    note = f" (the selection rule chose among several pure stage equilibria at {len(ambiguous)} state(s))" if ambiguous else ""
    return PREResult(
        found=True,
        policy=policy,
        values=values,
        failed_state=None,
        definitive=True,
        message=f"found a pure {lam:g}-power-regularising equilibrium of {game.name!r}{note}",
        ambiguous_states=tuple(ambiguous),
    )


def _failure(game: Game, space: StateSpace, lam: float, state: Hashable, ambiguous: list[Hashable]) -> PREResult:
    later: set[Hashable] = set()
    todo = [state]
    while todo:
        for nxt in space.successors(todo.pop()):
            if nxt not in later:
                later.add(nxt)
                todo.append(nxt)
    later.discard(state)
    choices = [s for s in ambiguous if s in later]
    head = f"no pure profile is a {lam:g}-power-regularised stage equilibrium at state {state!r} of {game.name!r}"
    if choices:
        message = (
            f"{head} given the selected continuation, so no pure PRE under the selection rule (highest total "
            f"regularised value); later states {choices} had several pure stage equilibria, so another choice "
            "there might admit a pure PRE"
        )
    else:
        message = f"{head}, and every later state had a unique pure stage equilibrium: no pure PRE exists"
    return PREResult(
        found=False,
        policy=None,
        values=None,
        failed_state=state,
        definitive=not choices,
        message=message,
        ambiguous_states=tuple(ambiguous),
    )


def describe_policy(game: Game, result: PREResult) -> dict[str, dict[str, str]]:
    """Agent name -> state label -> action name of a found pure equilibrium (empty if none)."""
    out: dict[str, dict[str, str]] = {name: {} for name in game.agents}
    if result.policy is None:
        return out
    for (i, state), probs in result.policy.table.items():
        out[game.agents[i]][game.state_label(state)] = game.action_names(i)[int(np.argmax(probs))]
    return out
