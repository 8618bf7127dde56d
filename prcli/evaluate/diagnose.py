"""Where PRIM's training-time power estimate is right and where it is wrong (issue 13).

For a run's ego agents we put three numbers side by side at each state ``s``, all 1-step power of the
co-players over ego ``i`` (aggregated over co-players as the run's config says):

* ``true_power``: the ground truth of ``prcli eval`` — the determinised policies' undiscounted return
  ``V_i(s)`` minus its minimum over j's one-step deviations, valued exactly (the dynamic programme of
  :class:`prcli.exact.power.ExactPower` on enumerable games; otherwise the branch engine of
  :func:`prcli.evaluate.engine.deviation_power`, :class:`prcli.evaluate.engine.BranchEngine`, with one
  branch per action of j, along the episode and from each sampled state);
* ``estimated_power``: PRIM's estimate as training computes it (:class:`prcli.train.estimators.counterfactual.PrimPowerReward`):
  ``[r_i + γ V(s')] − [r_i + γ V(s'_adv)]`` with the greedy joint action, j's action swapped for its
  learned adversary's greedy one, ``V`` the ego's saved critic (or task-value net) and ``γ`` the PPO gamma;
* ``exhaustive_estimate``: the same with the minimum over all of j's actions (the "ablate adversary" row).

The states are the determinised start-state episode (as ``prcli eval`` walks it) and a seeded sample of
training-distribution states (visited by the stochastic policies; domain-randomised ones where the game
``supports_random_states``). Summaries and the JSON live in :mod:`prcli.report.diagnosis`; loading a run's
policies, critics and adversaries in :mod:`prcli.experiments.diagnose`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Hashable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from prcli.errors import PrcliError
from prcli.evaluate.engine import BranchEngine
from prcli.exact.power import Aggregate, aggregate_power, one_step_power
from prcli.games.actors import Actor, ValueFn, observe, sample_actions
from prcli.games.base import Game

TIE = 1e-6  # deviation values within this of the minimum are all "worst" actions


@dataclass
class StepRow:
    """The three powers of one ego at one state, with the actions behind them.

    ``adversary_action``/``worst_action``/``adversary_is_worst`` are per co-player (name -> value);
    ``adversary_*`` are None without a learned (or fixed) adversary.
    """

    t: int
    time_left: int
    agent: str
    true_power: float
    estimated_power: float
    exhaustive_estimate: float
    worst_action: dict[str, str]
    adversary_action: dict[str, str] | None
    adversary_is_worst: dict[str, bool] | None
    return_to_go: float  # the ego's true on-policy return from this state (undiscounted)
    source: str = "episode"  # episode | visited | random
    state: str = ""


@dataclass
class Diagnosis:
    """Everything ``prcli diagnose`` reports on one run (see :func:`prcli.report.diagnosis.to_json`)."""

    run: str
    lam: float
    game: Game
    egos: list[int]
    episode: list[StepRow]
    samples: list[StepRow]
    setup: dict[str, Any] = field(default_factory=dict)
    critic: dict[str, Any] | None = None  # :class:`prcli.evaluate.critic_check.CriticCheck` JSON, when asked for


# ---------------------------------------------------------------- ground truth


def _exact_deviations(
    game: Game, actors: Mapping[int, Actor], states: Sequence[Hashable], aggregate: Aggregate
) -> tuple[np.ndarray, dict[int, np.ndarray]]:
    """Enumerable games: ``on (n, N)`` task values and ``dev[j] (n, |A_j|, N)`` one-step deviation values."""
    from prcli.evaluate.evaluation import ActorPolicy
    from prcli.exact.power import ExactPower

    n, big_n = len(states), game.num_agents
    ev = ExactPower(game, ActorPolicy(game, actors, True), 1.0, aggregate)
    on = np.array([[ev.value(s, i) for i in range(big_n)] for s in states]).reshape(n, big_n)
    dev = {j: np.zeros((n, game.num_actions(j), big_n)) for j in range(big_n)}
    for k, s in enumerate(states):
        if game.is_terminal(s):
            continue
        for j in range(big_n):
            for i in range(big_n):
                if i != j:
                    dev[j][k, :, i] = ev.deviation_values(s, i, j)
    return on, dev


def _engine_deviations(
    game: Game, actors: Mapping[int, Actor], starts: Sequence[Hashable], rng: np.random.Generator, *, along: bool
) -> tuple[BranchEngine, np.ndarray, dict[int, np.ndarray]]:
    """The branch engine's ``on`` and ``dev[j]`` (as :func:`_exact_deviations`), one row per start or per step.

    ``along``: one start, a row per on-policy step of its episode; else a row per start (its first step).
    Each deviation is a ``sched`` branch (j plays b for one step, then everyone on policy), valued exactly
    under determinised policies and deterministic transitions.
    """
    big_n = game.num_agents
    modes = [(j, b, ("sched", j, ((0, b),))) for j in range(big_n) for b in range(game.num_actions(j))]
    if along:
        requests = {t: [(0, ("sched", j, ((t, b),))) for j, b, _ in modes] for t in range(game.horizon)}
    else:
        requests = {0: [(e, mode) for e in range(len(starts)) for _, _, mode in modes]}
    engine = BranchEngine(game, actors, rng, deterministic=True)
    engine.run(starts, requests)
    rows = [(0, t) for t in range(len(engine.traj[0]))] if along else [(e, 0) for e in range(len(starts))]
    on = np.zeros((len(rows), big_n))
    dev = {j: np.zeros((len(rows), game.num_actions(j), big_n)) for j in range(big_n)}
    for r, (e, t) in enumerate(rows):
        v = engine.value(e, t)
        if v is None:
            continue
        on[r] = v
        for j in range(big_n):
            for b in range(game.num_actions(j)):
                mode = ("sched", j, ((t if along else 0, b),))
                dev[j][r, b] = engine.value(e, t, mode)
    return engine, on, dev


def _truth(
    on: np.ndarray, dev: Mapping[int, np.ndarray], egos: Sequence[int], n_agents: int, aggregate: Aggregate
) -> tuple[np.ndarray, dict[tuple[int, int], np.ndarray]]:
    """``truth (n, N)`` aggregated over co-players and the per-(i, j) ``(n, |A_j|)`` deviation values."""
    truth = np.zeros((len(on), n_agents))
    per_pair = {}
    for i in egos:
        cops = [j for j in range(n_agents) if j != i]  # (no Game here: the arrays' agents)
        for j in cops:
            per_pair[(i, j)] = dev[j][:, :, i]
        powers = np.stack([one_step_power(on[:, i], per_pair[(i, j)]) for j in cops], axis=1)
        truth[:, i] = aggregate_power(np.maximum(powers, 0.0), aggregate)
    return truth, per_pair


# ---------------------------------------------------------------- PRIM's estimate


def _estimate(
    game: Game,
    states: Sequence[Hashable],
    actors: Mapping[int, Actor],
    values: Mapping[int, ValueFn],
    adversaries: Mapping[tuple[int, int], Actor] | None,
    gamma: float,
    aggregate: Aggregate,
    rng: np.random.Generator,
) -> tuple[np.ndarray, np.ndarray, dict[tuple[int, int], np.ndarray]]:
    """``estimated (n, N)``, ``exhaustive (n, N)`` and the adversaries' greedy actions per (ego, co-player).

    The greedy joint action's ``r_i + γ V_i(s')`` minus the counterfactual's, j's action replaced by its
    adversary's greedy action (estimated) or by every action, keeping the minimum (exhaustive). Without
    adversaries the estimate is the exhaustive one, as PRIM's no-adversary ablation trains on it.
    """
    n, big_n = len(states), game.num_agents
    joint = np.stack([actors[i].probs(states, observe(game, states, i)).argmax(axis=1) for i in range(big_n)], axis=1)
    nxt_on, rew_on = game.step_batch(states, joint, rng)
    branches: dict[int, list[tuple[list[Hashable], np.ndarray]]] = {}
    for j in range(big_n):
        branches[j] = []
        for b in range(game.num_actions(j)):
            cf = joint.copy()
            cf[:, j] = b
            branches[j].append(game.step_batch(states, cf, rng))
    est, exh = np.zeros((n, big_n)), np.zeros((n, big_n))
    chosen: dict[tuple[int, int], np.ndarray] = {}
    for i, value in values.items():
        cops = game.coplayers(i)
        everything = [*nxt_on, *(s for j in cops for nxt, _ in branches[j] for s in nxt)]
        v = value.values(everything)  # one batched value call, as the PRIM hook makes
        q_on = rew_on[:, i] + gamma * v[:n]
        offset, e_pows, x_pows = n, [], []
        for j in cops:
            q = np.empty((game.num_actions(j), n))
            for b, (_, rew) in enumerate(branches[j]):
                q[b] = rew[:, i] + gamma * v[offset : offset + n]
                offset += n
            x_pows.append(one_step_power(q_on, q.T))
            if adversaries is not None and (i, j) in adversaries:
                chosen[(i, j)] = adversaries[(i, j)].probs(states, observe(game, states, j)).argmax(axis=1)
                e_pows.append(one_step_power(q_on, q[chosen[(i, j)], np.arange(n)][:, None]))
            else:
                e_pows.append(x_pows[-1])
        est[:, i] = aggregate_power(np.stack(e_pows, axis=1), aggregate)
        exh[:, i] = aggregate_power(np.stack(x_pows, axis=1), aggregate)
    return est, exh, chosen


#: a run's own power estimator: ``(states, joint actions (n, N)) -> power (n,)`` on one ego
PowerEstimator = Callable[[Sequence[Hashable], np.ndarray], np.ndarray]


def _own_estimates(
    est: np.ndarray,
    game: Game,
    actors: Mapping[int, Actor],
    states: Sequence[Hashable],
    estimators: Mapping[int, PowerEstimator] | None,
) -> None:
    """Overwrite ``est[:, i]`` with ego i's own estimator at the greedy joint action (in place)."""
    if not estimators or not len(states):
        return
    joint = np.stack([actors[i].probs(states, observe(game, states, i)).argmax(axis=1) for i in range(game.num_agents)], axis=1)
    for i, estimate in estimators.items():
        est[:, i] = estimate(states, joint)


# ---------------------------------------------------------------- states


def state_time(state: Hashable, default: int = 0) -> int:
    """A state's time step: ``state.t`` (kitchens), the first field of a ``(t, s)`` Markov state, else ``default``."""
    t = getattr(state, "t", None)
    if isinstance(t, int):
        return t
    if isinstance(state, tuple) and state and isinstance(state[0], int | np.integer):
        return int(state[0])
    return default


def training_states(
    game: Game, actors: Mapping[int, Actor], n: int, rng: np.random.Generator, *, dr_prob: float = 0.0
) -> list[tuple[str, Hashable, int]]:
    """``(source, state, t)``: n states visited by the sampled (stochastic) policies and n from ``random_state``.

    Visited states come from lock-step episodes that start domain-randomised with probability ``dr_prob``
    (as training's envs do); the ``random`` source exists only where the game ``supports_random_states``.
    """
    if n <= 0:
        return []
    randomised = game.supports_random_states
    episodes = max(1, math.ceil(4 * n / max(1, game.horizon)))
    cur: list[tuple[Hashable, int]] = []
    for _ in range(episodes):
        s = game.random_state(rng) if randomised and rng.random() < dr_prob else game.sample_initial(rng)
        cur.append((s, state_time(s)))
    pool: list[tuple[Hashable, int]] = []
    for _ in range(game.horizon):
        cur = [(s, t) for s, t in cur if not game.is_terminal(s) and t < game.horizon]
        if not cur:
            break
        pool.extend(cur)
        states = [s for s, _ in cur]
        probs = [actors[i].probs(states, observe(game, states, i)) for i in range(game.num_agents)]
        joint = np.stack([sample_actions(p, rng) for p in probs], axis=1)
        nxt, _ = game.step_batch(states, joint, rng)
        cur = [(s2, t + 1) for s2, (_, t) in zip(nxt, cur, strict=True)]
    picks = sorted(int(k) for k in rng.choice(len(pool), size=min(n, len(pool)), replace=False)) if pool else []
    out = [("visited", pool[k][0], pool[k][1]) for k in picks]
    if randomised:
        for _ in range(n):
            s = game.random_state(rng)
            if not game.is_terminal(s):
                out.append(("random", s, state_time(s)))
    return out


# ---------------------------------------------------------------- the diagnosis


def _rows(
    game: Game,
    egos: Sequence[int],
    states: Sequence[tuple[str, Hashable, int]],
    truth: np.ndarray,
    per_pair: Mapping[tuple[int, int], np.ndarray],
    on: np.ndarray,
    est: np.ndarray,
    exh: np.ndarray,
    chosen: Mapping[tuple[int, int], np.ndarray],
) -> list[StepRow]:
    rows = []
    for k, (source, s, t) in enumerate(states):
        for i in egos:
            cops = game.coplayers(i)
            worst, adv, hit = {}, {}, {}
            for j in cops:
                q, name = per_pair[(i, j)][k], game.agents[j]
                worst[name] = game.action_names(j)[int(q.argmin())]
                if (i, j) in chosen:
                    a = int(chosen[(i, j)][k])
                    adv[name], hit[name] = game.action_names(j)[a], bool(q[a] <= q.min() + TIE)
            rows.append(
                StepRow(
                    t=t,
                    time_left=game.horizon - t,
                    agent=game.agents[i],
                    true_power=float(truth[k, i]),
                    estimated_power=float(est[k, i]),
                    exhaustive_estimate=float(exh[k, i]),
                    worst_action=worst,
                    adversary_action=adv or None,
                    adversary_is_worst=hit or None,
                    return_to_go=float(on[k, i]),
                    source=source,
                    state=game.state_label(s) if source != "episode" else "",
                )
            )
    return rows


def diagnose(
    game: Game,
    actors: Mapping[int, Actor],
    values: Mapping[int, ValueFn],
    *,
    gamma: float,
    adversaries: Mapping[tuple[int, int], Actor] | None = None,
    aggregate: Aggregate = "mean",
    samples: int = 64,
    seed: int = 0,
    dr_prob: float = 0.0,
    run: str = "",
    lam: float = 0.0,
    estimators: Mapping[int, PowerEstimator] | None = None,
) -> Diagnosis:
    """Truth vs PRIM's estimate for each ego in ``values`` (its ``V``), on the episode and on sampled states.

    The episode starts from ``game.sample_initial(default_rng(0))``, as ``prcli eval`` does; the samples
    are drawn with ``seed``. ``adversaries`` maps ``(ego, co-player)`` to the co-player's adversary.
    ``estimators`` (per ego) replace the critic-based estimate by the run's own power estimator
    (``power_estimator: ground_truth`` or ``distilled``), called on the states and the greedy joint action.
    """
    if game.num_agents < 2:
        raise PrcliError(f"{game.name} has one agent: no co-player whose action a counterfactual step could swap")
    if not values:
        raise PrcliError("no ego agent to diagnose: the run has no learning agent with a value function")
    if samples < 0:
        raise PrcliError(f"--samples must be >= 0, got {samples}")
    egos = sorted(values)
    start_rng = np.random.default_rng(0)
    if game.enumerable:  # prcli eval's exact dynamic programme, along one greedy walk
        from prcli.evaluate.rollout import on_policy_trajectory

        path, _, _ = on_policy_trajectory(game, actors, start_rng, True)
        on, dev = _exact_deviations(game, actors, path, aggregate)
        truth, per_pair = _truth(on, dev, egos, game.num_agents, aggregate)
        engine_name = "exact"
    else:  # prcli eval's branch engine, one walk: its per-action deviations give the truth and the worst actions
        start = game.sample_initial(start_rng)
        engine, on, dev = _engine_deviations(game, actors, [start], np.random.default_rng(0), along=True)
        path = [node[1] for node in engine.traj[0]]
        truth, per_pair = _truth(on, dev, egos, game.num_agents, aggregate)
        engine_name = "shared" if game.deterministic_transitions else "sampled"
    rng = np.random.default_rng(seed)
    est, exh, chosen = _estimate(game, path, actors, values, adversaries, gamma, aggregate, rng)
    _own_estimates(est, game, actors, path, estimators)
    episode = _rows(game, egos, [("episode", s, t) for t, s in enumerate(path)], truth, per_pair, on, est, exh, chosen)
    drawn = training_states(game, actors, samples, rng, dr_prob=dr_prob)
    sample_rows: list[StepRow] = []
    if drawn:
        states = [s for _, s, _ in drawn]
        if game.enumerable:
            on_s, dev_s = _exact_deviations(game, actors, states, aggregate)
        else:
            _, on_s, dev_s = _engine_deviations(game, actors, states, np.random.default_rng(seed), along=False)
        truth_s, pair_s = _truth(on_s, dev_s, egos, game.num_agents, aggregate)
        est_s, exh_s, chosen_s = _estimate(game, states, actors, values, adversaries, gamma, aggregate, rng)
        _own_estimates(est_s, game, actors, states, estimators)
        sample_rows = _rows(game, egos, drawn, truth_s, pair_s, on_s, est_s, exh_s, chosen_s)
    single_start = len(game.initial_distribution()) == 1
    setup = {
        "game": game.name,
        "horizon": game.horizon,
        "gamma": gamma,
        "aggregate": aggregate,
        "truth_engine": engine_name,
        "episode_sum_is_eval_power": bool(game.deterministic_transitions and (single_start or not game.enumerable)),
        "adversaries": adversaries is not None and bool(adversaries),
        "own_estimator": bool(estimators),
        "samples_requested": samples,
        "seed": seed,
    }
    return Diagnosis(run, lam, game, egos, episode, sample_rows, setup)
